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
#include "actseq/predictor/process_group.hpp"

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
  // Data-parallel training from now on (process_group.hpp; `group` must outlive the Trainer): rank 0's parameters
  // and buffers replace every rank's, each train_epoch batch is this rank's share of a global batch, and each step
  // applies the gradient of the global batch's mean loss (the ranks' gradients of their summed losses, summed over
  // the ranks and divided by the global batch's size: no C++ DDP module exists). At each epoch's end the BatchNorm
  // running statistics are averaged over the ranks (the mean is then the one-process run's; the forward pass still
  // normalises by each rank's own batch, so with batch_norm a run's weights depend on the world size).
  void distribute(ProcessGroup& group);
  // Reseeds LibTorch's default generator (dropout's masks): a data-parallel run draws each (epoch, rank)'s masks
  // from their own seed, so a resumed run needs no other rank's generator state.
  void reseed(std::uint64_t seed);
  // One pass over `loader` in training mode (dropout on), one Adam step per batch (mnist's train()). In a
  // data-parallel run, samples_done and the losses are the global batches', and the epoch has `global_batches`
  // steps: a rank whose loader ends sooner (its share of a last batch smaller than the world is empty) adds nothing
  // to the remaining sums but takes part in them.
  EpochLoss train_epoch(BatchLoader& loader, const BatchDone& batch_done = {}, std::size_t global_batches = 0);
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
