// The registration functions of the command table (command_table.cpp), one per row, each in the cmd_*.cpp of the
// binary that runs it. A binary links only its own command files: the functions are declared weak, so in any other
// binary a row's registration is null (the runner registers only its own binary's rows).
#pragma once

#include <CLI/CLI.hpp>

namespace actseq::cli {

// actseq (light)
[[gnu::weak]] void register_map_commands(CLI::App& group);             // cmd_map.cpp: map info, map render
[[gnu::weak]] void register_tracks_commands(CLI::App& group);          // cmd_tracks.cpp: tracks info
[[gnu::weak]] void register_dataset_commands(CLI::App& group);         // cmd_dataset.cpp: dataset stats, check
[[gnu::weak]] void register_raster_command(CLI::App& command);         // cmd_raster.cpp: raster
[[gnu::weak]] void register_label_command(CLI::App& command);          // cmd_label.cpp: label
[[gnu::weak]] void register_dataset_build_command(CLI::App& command);  // cmd_dataset_build.cpp: from Argoverse
[[gnu::weak]] void register_eval_command(CLI::App& command);           // cmd_eval.cpp: eval (file, baseline)
[[gnu::weak]] void register_baseline_command(CLI::App& command);       // cmd_eval.cpp: baseline
// actseq-sim (SUMO)
[[gnu::weak]] void register_sim_commands(CLI::App& group);                  // cmd_sim.cpp: sim run
[[gnu::weak]] void register_check_labeler_command(CLI::App& command);       // cmd_check_labeler.cpp
[[gnu::weak]] void register_dataset_build_sumo_command(CLI::App& command);  // cmd_dataset_build_sumo.cpp
[[gnu::weak]] void register_export_argoverse_command(CLI::App& command);    // cmd_export_argoverse.cpp
// actseq-torch (LibTorch)
[[gnu::weak]] void register_train_command(CLI::App& command);       // cmd_train.cpp: train
[[gnu::weak]] void register_predict_command(CLI::App& command);     // cmd_train.cpp: predict
[[gnu::weak]] void register_eval_model_command(CLI::App& command);  // cmd_eval_model.cpp: eval --model
// actseq-replay (SUMO and LibTorch)
[[gnu::weak]] void register_replay_command(CLI::App& command);  // cmd_replay.cpp: replay

}  // namespace actseq::cli
