#include "actseq/predictor/trainer.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "actseq/eval/prediction_metrics.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_files.hpp"

namespace actseq::predictor {

namespace {

constexpr std::int64_t kSteps = static_cast<std::int64_t>(future_step_count);
constexpr std::int64_t kClasses = static_cast<std::int64_t>(data::action_count);

// The batch's floats as [n, 5, channels, R, R] without a copy: valid while the batch lives.
torch::Tensor input_tensor(Batch& batch, const ModelConfig& config) {
  const std::int64_t r = config.resolution_px;
  return torch::from_blob(batch.inputs.data(),
                          {static_cast<std::int64_t>(batch.size), static_cast<std::int64_t>(raster_frame_count),
                           static_cast<std::int64_t>(config.raster_spec().channels_per_frame()), r, r},
                          torch::kFloat32);
}
torch::Tensor label_tensor(Batch& batch) {
  return torch::from_blob(batch.labels.data(), {static_cast<std::int64_t>(batch.size), kSteps}, torch::kInt64);
}

// Mean per-step cross entropy: every (sample, step) pair is one classification.
torch::Tensor step_loss(const torch::Tensor& logits, const torch::Tensor& labels) {
  return torch::nn::functional::cross_entropy(logits.reshape({-1, kClasses}), labels.reshape({-1}));
}

// The tensors' values back to back, as one float buffer for one sum over the ranks (DDP's bucket, in one piece).
std::vector<float> flatten(const std::vector<torch::Tensor>& tensors, std::size_t extra) {
  std::vector<float> flat;
  for (const torch::Tensor& t : tensors) {
    const torch::Tensor values = t.to(torch::kFloat32).contiguous();
    flat.insert(flat.end(), values.data_ptr<float>(), values.data_ptr<float>() + values.numel());
  }
  flat.resize(flat.size() + extra, 0.0F);
  return flat;
}

// `flat` (flatten's layout) times `scale` back into the tensors.
void unflatten(const std::vector<float>& flat, double scale, std::vector<torch::Tensor>& tensors) {
  std::size_t at = 0;
  torch::NoGradGuard no_grad;
  for (torch::Tensor& t : tensors) {
    const auto n = static_cast<std::size_t>(t.numel());
    const torch::Tensor values =
        torch::from_blob(const_cast<float*>(flat.data() + at), t.sizes(), torch::kFloat32);  // NOLINT: read only
    t.copy_(values * scale);
    at += n;
  }
}

}  // namespace

struct Trainer::Parts {
  ModelConfig config;
  ActionNet net;
  torch::optim::Adam optimizer;
  ProcessGroup* group = nullptr;  // set by distribute()

  // The floating-point buffers (BatchNorm's running mean and variance; num_batches_tracked is equal on every rank).
  std::vector<torch::Tensor> float_buffers() {
    std::vector<torch::Tensor> buffers;
    for (const torch::Tensor& b : net->buffers())
      if (b.is_floating_point()) buffers.push_back(b);
    return buffers;
  }
  // The ranks' mean of `tensors`, or with rank_zero_only rank 0's values on every rank.
  void agree(std::vector<torch::Tensor> tensors, bool rank_zero_only) {
    std::vector<float> flat = flatten(tensors, 0);
    if (rank_zero_only && group->rank() != 0) std::fill(flat.begin(), flat.end(), 0.0F);
    group->sum(flat);
    unflatten(flat, rank_zero_only ? 1.0 : 1.0 / static_cast<double>(group->size()), tensors);
  }
};

Trainer::Trainer(const ModelConfig& config, std::uint64_t seed, unsigned threads) {
  // Threads, seed, then the net's initial weights: the order of a run's first random draws.
  torch::set_num_threads(static_cast<int>(threads));
  torch::manual_seed(seed);
  ActionNet net(config);
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(config.training.learning_rate));
  parts_ = std::make_unique<Parts>(Parts{config, std::move(net), std::move(optimizer)});
}
Trainer::Trainer(Trainer&&) noexcept = default;
Trainer& Trainer::operator=(Trainer&&) noexcept = default;
Trainer::~Trainer() = default;

const ModelConfig& Trainer::config() const { return parts_->config; }

void Trainer::set_learning_rate(double learning_rate) {
  for (auto& group : parts_->optimizer.param_groups()) {
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(learning_rate);
  }
}

void Trainer::distribute(ProcessGroup& group) {
  parts_->group = &group;
  // Equal seeds give equal initial weights, but a resumed rank could read another checkpoint: rank 0's wins.
  parts_->agree(parts_->net->parameters(), true);
  parts_->agree(parts_->float_buffers(), true);
}

void Trainer::reseed(std::uint64_t seed) { torch::manual_seed(seed); }

EpochLoss Trainer::train_epoch(BatchLoader& loader, const BatchDone& batch_done, std::size_t global_batches) {
  ActionNet& net = parts_->net;
  torch::optim::Adam& optimizer = parts_->optimizer;
  net->train();
  double loss_sum = 0;
  std::size_t done = 0;
  if (parts_->group == nullptr) {
    while (std::optional<Batch> batch = loader.next()) {
      optimizer.zero_grad();
      const torch::Tensor loss = step_loss(net->forward(input_tensor(*batch, parts_->config)), label_tensor(*batch));
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>() * static_cast<double>(batch->size);
      done += batch->size;
      loader.recycle(std::move(*batch));
      if (batch_done) batch_done(done, loss_sum / static_cast<double>(done));
    }
    return {loss_sum / static_cast<double>(std::max<std::size_t>(done, 1)), done};
  }
  std::vector<torch::Tensor> parameters = net->parameters();
  for (std::size_t step = 0; step < std::max(global_batches, loader.batch_count()); ++step) {
    optimizer.zero_grad();
    for (torch::Tensor& p : parameters)
      if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    // This rank's summed loss; its gradient summed over the ranks and divided by their sample count is the gradient
    // of the global batch's mean loss. The sample count and the loss sum ride in the same buffer.
    double samples = 0;
    double rank_loss = 0;
    if (std::optional<Batch> batch = loader.next()) {
      samples = static_cast<double>(batch->size);
      const torch::Tensor loss = step_loss(net->forward(input_tensor(*batch, parts_->config)), label_tensor(*batch));
      (loss * samples).backward();
      rank_loss = loss.item<double>() * samples;
      loader.recycle(std::move(*batch));
    }
    std::vector<torch::Tensor> gradients;
    gradients.reserve(parameters.size());
    for (torch::Tensor& p : parameters) gradients.push_back(p.grad());
    std::vector<float> flat = flatten(gradients, 2);
    flat[flat.size() - 2] = static_cast<float>(samples);
    flat[flat.size() - 1] = static_cast<float>(rank_loss);
    parts_->group->sum(flat);
    const double global_samples = flat[flat.size() - 2];
    unflatten(flat, 1.0 / std::max(global_samples, 1.0), gradients);
    optimizer.step();
    loss_sum += flat[flat.size() - 1];
    done += static_cast<std::size_t>(std::lround(global_samples));
    if (batch_done) batch_done(done, loss_sum / static_cast<double>(std::max<std::size_t>(done, 1)));
  }
  parts_->agree(parts_->float_buffers(), false);
  return {loss_sum / static_cast<double>(std::max<std::size_t>(done, 1)), done};
}

Validation Trainer::validate(BatchLoader& loader) {
  ActionNet& net = parts_->net;
  std::vector<float> probabilities;  // n x 30 x 5
  std::vector<data::Action> labels;  // n x 30
  net->eval();
  torch::NoGradGuard no_grad;
  double loss_sum = 0;
  std::size_t seen = 0;
  while (std::optional<Batch> batch = loader.next()) {
    const torch::Tensor logits = net->forward(input_tensor(*batch, parts_->config));
    loss_sum += step_loss(logits, label_tensor(*batch)).item<double>() * static_cast<double>(batch->size);
    const torch::Tensor p = torch::softmax(logits, -1).contiguous();
    probabilities.insert(probabilities.end(), p.data_ptr<float>(), p.data_ptr<float>() + p.numel());
    for (std::int64_t value : batch->labels) labels.push_back(static_cast<data::Action>(value));
    seen += batch->size;
    loader.recycle(std::move(*batch));
  }
  const eval::StepMetrics metrics = eval::score_steps(eval::ProbabilityRows{probabilities, future_step_count}, labels);
  Validation v;
  v.loss = seen == 0 ? 0 : loss_sum / static_cast<double>(seen);
  v.mean_ap = metrics.mean_ap.value_or(0.0);
  for (std::size_t c = 0; c < data::action_count; ++c) v.ap[c] = metrics.classes[c].ap.value_or(0.0);
  return v;
}

void Trainer::save(const std::filesystem::path& checkpoint, const std::filesystem::path& weights,
                   const TrainingState& state) {
  save_checkpoint(parts_->net, parts_->optimizer, state, checkpoint);
  save_weights(parts_->net, weights);
}

TrainingState Trainer::resume(const ModelFolder& folder) {
  return load_checkpoint(parts_->net, parts_->optimizer, folder.checkpoint_file());
}

std::string torch_version() { return TORCH_VERSION; }

}  // namespace actseq::predictor
