// The registration functions of the command table (command_table.cpp), one per row, each in the cmd_*.cpp of the
// binary that runs it. A binary links only its own command files. command_table.cpp alone refers to these functions
// weakly (it defines ACTSEQ_CLI_REF as [[gnu::weak]] before including this file), so in any other
// binary a row's registration is null (the runner registers only its own binary's rows). Everywhere else they are
// plain declarations: their definitions are strong, and a function defined in two linked files fails the link. The
// command files must stay sources of their executables: a weak reference does not pull a file out of a library.
#pragma once

#include <CLI/CLI.hpp>

#ifndef ACTSEQ_CLI_REF
#define ACTSEQ_CLI_REF
#endif

namespace actseq::cli {

// actseq (light): cmd_map.cpp (map info, render), cmd_tracks.cpp, cmd_dataset.cpp (dataset stats, check),
// cmd_raster.cpp, cmd_label.cpp, cmd_dataset_build.cpp (from Argoverse), cmd_eval.cpp (eval of a file or baseline;
// baseline)
ACTSEQ_CLI_REF void register_map_commands(CLI::App& group);
ACTSEQ_CLI_REF void register_tracks_commands(CLI::App& group);
ACTSEQ_CLI_REF void register_dataset_commands(CLI::App& group);
ACTSEQ_CLI_REF void register_raster_command(CLI::App& command);
ACTSEQ_CLI_REF void register_label_command(CLI::App& command);
ACTSEQ_CLI_REF void register_dataset_build_command(CLI::App& command);
ACTSEQ_CLI_REF void register_eval_command(CLI::App& command);
ACTSEQ_CLI_REF void register_baseline_command(CLI::App& command);
// actseq-sim (SUMO): cmd_sim.cpp (sim run), cmd_check_labeler.cpp, cmd_dataset_build_sumo.cpp,
// cmd_export_argoverse.cpp
ACTSEQ_CLI_REF void register_sim_commands(CLI::App& group);
ACTSEQ_CLI_REF void register_check_labeler_command(CLI::App& command);
ACTSEQ_CLI_REF void register_dataset_build_sumo_command(CLI::App& command);
ACTSEQ_CLI_REF void register_export_argoverse_command(CLI::App& command);
// actseq-torch (LibTorch): cmd_train.cpp (train, predict), cmd_eval_model.cpp (eval --model), cmd_calibrate.cpp
ACTSEQ_CLI_REF void register_train_command(CLI::App& command);
ACTSEQ_CLI_REF void register_predict_command(CLI::App& command);
ACTSEQ_CLI_REF void register_eval_model_command(CLI::App& command);
ACTSEQ_CLI_REF void register_calibrate_command(CLI::App& command);
// actseq-replay (SUMO and LibTorch): cmd_replay.cpp
ACTSEQ_CLI_REF void register_replay_command(CLI::App& command);

}  // namespace actseq::cli
