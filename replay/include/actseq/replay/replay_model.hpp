// A trained model folder (config.json + weights.pt, train_model.hpp) as the replay's BatchPredictor: eval mode, no
// augmentation, softmax per step. LibTorch stays in replay_model.cpp.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "actseq/replay/replay_online.hpp"

namespace actseq::replay {

// Reads MODEL_DIR/config.json and MODEL_DIR/weights.pt (InputError naming the file when either is missing or
// damaged); `threads` LibTorch threads.
std::unique_ptr<BatchPredictor> load_replay_network(const std::filesystem::path& model_dir, unsigned threads);

// The config name of the model folder, for reports ("cpu").
std::string replay_network_name(const std::filesystem::path& model_dir);

}  // namespace actseq::replay
