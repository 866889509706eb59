// The light `actseq` and its heavy siblings: which commands live in actseq-sim (SUMO) and actseq-torch (LibTorch),
// and the hand-over that replaces the light process by the heavy binary beside it (execv, same argv).
#pragma once

#include <CLI/CLI.hpp>

namespace actseq::cli {

// The one-line descriptions `actseq --help` lists; the heavy binaries register their commands with the same text.
inline constexpr const char* kSimDescription = "SUMO simulation: recordings with known ground-truth actions";
inline constexpr const char* kTrainDescription =
    "Train the action-sequence network on a dataset: Adam, step decay (the config's learning rate, halved every "
    "lr_halve_every epochs), a fixed number of samples per epoch drawn by the paper's weighted sampling (x3 with a "
    "turn, x10 with a lane change in the horizon), per-step cross entropy, validation mAP after every epoch. Each "
    "epoch ends with checkpoint.pt, weights.pt, log.csv, curves.png and model.json written atomically; --resume "
    "continues a killed run with the same result.";
inline constexpr const char* kReplayDescription =
    "Closed-loop replay: step a SUMO scenario while the network predicts, online, the next 3 s of actions of the "
    "vehicles around an ego from the noisy recording so far; score the predictions against the SUMO truth and the "
    "labeler afterwards (mAP, top-N, by lead time, anticipation of maneuvers) and render a video.";
inline constexpr const char* kPredictDescription =
    "Per-step action probabilities (30 steps x 5 classes) of every sample of a dataset split from a trained model, "
    "into a predictions file (predictor/predictions.hpp documents the format; actseq eval reads it).";

// If argv names a command of a heavy binary (sim ..., train, predict, eval --model, dataset build --sumo, replay),
// execv()s that binary from the folder of /proc/self/exe with the same argv and never returns; throws ConfigError (exit
// code 2) naming what to build when it is missing. Returns normally for the light commands (eval without --model too).
void hand_over_heavy_command(int argc, char** argv);

// Entries for `actseq --help`: sim (after label), train and predict (after eval). Parsing never reaches them
// because hand_over_heavy_command runs first; if it did, they hand over too.
void register_sim_handover(CLI::App& app, int argc, char** argv);
void register_torch_handover(CLI::App& app, int argc, char** argv);
void register_replay_handover(CLI::App& app, int argc, char** argv);  // replay (actseq-replay: SUMO and LibTorch)

}  // namespace actseq::cli
