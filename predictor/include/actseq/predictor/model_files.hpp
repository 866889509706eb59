// The LibTorch files of a model folder (model_folder.hpp names them): weights.pt (a state dict Python's torch.load
// reads) and the training checkpoint (weights, Adam state, epoch, random state) that `actseq train --resume`
// continues from. Network::load and the Trainer read and write them; tests and benchmarks may too.
//
// weights.pt is torch::pickle_save of a dict {parameter or buffer name: tensor}, the format of Python's
// torch.save(model.state_dict()), so in Python:
//     import torch
//     state = torch.load("MODEL_DIR/weights.pt")   # {"layer0.weight": tensor, ...}
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>

#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_folder.hpp"

namespace actseq::predictor {

// Written atomically. Throws IoError naming the path.
void save_weights(ActionNet& net, const std::filesystem::path& path);
// Copies the file's tensors into net. A truncated or foreign file, a missing or extra name, a shape that differs
// from net's configuration: one InputError naming the file and the first problem.
void load_weights(ActionNet& net, const std::filesystem::path& path);

// checkpoint.pt: net, optimizer, TrainingState and the default CPU generator (dropout), written atomically.
void save_checkpoint(ActionNet& net, torch::optim::Adam& optimizer, const TrainingState& state,
                     const std::filesystem::path& path);
// Restores all of it; InputError naming the file when it is damaged or belongs to another configuration.
TrainingState load_checkpoint(ActionNet& net, torch::optim::Adam& optimizer, const std::filesystem::path& path);

}  // namespace actseq::predictor
