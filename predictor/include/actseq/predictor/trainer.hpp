// The network's training step, in the shape of pytorch/examples' cpp mnist `train()` / `test()`: a Trainer holds
// the network, its Adam optimizer and its configuration; train_epoch runs one epoch over a loader, validate scores
// one pass (loss and per-class AP). The epoch loop, the schedule, the subset and the folder's files are the
// caller's (training/train_model.cpp). LibTorch stays in trainer.cpp (this header is plain C++).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "actseq/data/action.hpp"
#include "actseq/predictor/batch_loader.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/model_folder.hpp"

namespace actseq::predictor {

struct EpochLoss {
  double mean_loss = 0;  // per-step cross entropy, averaged over the epoch's samples
  std::size_t samples = 0;
};

struct Validation {
  double loss = 0;  // per-step cross entropy, averaged over the samples
  double mean_ap = 0;
  std::array<double, data::action_count> ap{};  // 0 for a class absent from the labels
};

class Trainer {
 public:
  // Called after each training batch: the epoch's samples so far and their mean loss.
  using BatchDone = std::function<void(std::size_t samples_done, double mean_loss)>;

  // Sets LibTorch's (process-wide) thread count, seeds its default generator with `seed` and builds the network
  // and Adam (learning rate config.training.learning_rate) from it: a run's weights follow from (config, seed).
  Trainer(const ModelConfig& config, std::uint64_t seed, unsigned threads);
  Trainer(Trainer&&) noexcept;
  Trainer& operator=(Trainer&&) noexcept;
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;
  ~Trainer();

  const ModelConfig& config() const;
  void set_learning_rate(double learning_rate);
  // One pass over `loader` in training mode (dropout on), one Adam step per batch (mnist's train()).
  EpochLoss train_epoch(BatchLoader& loader, const BatchDone& batch_done = {});
  // One pass over `loader` in eval mode, no gradients (mnist's test()): the loss and the APs of the step labels.
  Validation validate(BatchLoader& loader);

  // The checkpoint (net, Adam, `state`, the generator) and the weights, to the given paths: the staged
  // checkpoint.pt and weights.pt of an epoch's file set (train_model.cpp commits them with the log and model.json).
  void save(const std::filesystem::path& checkpoint, const std::filesystem::path& weights, const TrainingState& state);
  // Restores the net, Adam and the generator from the folder's checkpoint.pt; InputError naming it when damaged.
  TrainingState resume(const ModelFolder& folder);

 private:
  struct Parts;  // the LibTorch module and optimizer
  std::unique_ptr<Parts> parts_;
};

// The LibTorch version the network runs on ("1.13.1"), for model.json.
std::string torch_version();

}  // namespace actseq::predictor
