// Registration of the actseq subcommands: one function per command group, each in its own cmd_*.cpp.
#pragma once

#include <CLI/CLI.hpp>

namespace actseq::cli {

void register_map_commands(CLI::App& app);              // cmd_map.cpp: map info, map render
void register_tracks_commands(CLI::App& app);           // cmd_tracks.cpp: tracks info
void register_dataset_commands(CLI::App& app);          // cmd_dataset.cpp: dataset stats, dataset check
void register_raster_command(CLI::App& app);            // cmd_raster.cpp: raster
void register_label_command(CLI::App& app);             // cmd_label.cpp: label
void register_sim_commands(CLI::App& app);              // cmd_sim.cpp: sim run, ...
void register_check_labeler_command(CLI::App& app);     // cmd_check_labeler.cpp: sim check-labeler (after sim)
void register_dataset_build_commands(CLI::App& app);    // cmd_dataset_build.cpp: dataset build (after dataset)
void register_export_argoverse_command(CLI::App& app);  // cmd_dataset_build_sumo.cpp: sim export-argoverse
void register_eval_command(CLI::App& app);              // cmd_eval.cpp: eval (actseq-torch: with --model)
void register_baseline_command(CLI::App& app);          // cmd_eval.cpp: baseline
void register_train_commands(CLI::App& app);            // cmd_train.cpp: train, predict
void register_replay_command(CLI::App& app);            // cmd_replay.cpp: replay (actseq-replay)

}  // namespace actseq::cli
