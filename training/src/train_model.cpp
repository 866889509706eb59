#include "actseq/training/train_model.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/folder_lock.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/eval/prediction_metrics.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_files.hpp"
#include "actseq/predictor/predictions.hpp"
#include "actseq/predictor/raster.hpp"
#include "actseq/predictor/sampling.hpp"
#include "actseq/render/line_chart.hpp"

namespace actseq::training {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using predictor::ActionNet;
using predictor::Batch;
using predictor::BatchLoader;
using predictor::ModelConfig;

constexpr std::int64_t kSteps = static_cast<std::int64_t>(predictor::future_step_count);
constexpr std::int64_t kClasses = static_cast<std::int64_t>(data::action_count);

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// splitmix64: independent seeds per epoch from one run seed.
std::uint64_t mix(std::uint64_t seed, std::uint64_t salt) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (salt + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The batch's floats as [n, 5, 7, R, R] without a copy: valid while the batch lives.
torch::Tensor input_tensor(Batch& batch, const ModelConfig& config) {
  const std::int64_t r = config.resolution_px;
  return torch::from_blob(
      batch.inputs.data(),
      {static_cast<std::int64_t>(batch.size), static_cast<std::int64_t>(predictor::raster_frame_count),
       static_cast<std::int64_t>(predictor::raster_channels_per_frame), r, r},
      torch::kFloat32);
}
torch::Tensor label_tensor(Batch& batch) {
  return torch::from_blob(batch.labels.data(), {static_cast<std::int64_t>(batch.size), kSteps}, torch::kInt64);
}

// Mean per-step cross entropy: every (sample, step) pair is one classification.
torch::Tensor step_loss(const torch::Tensor& logits, const torch::Tensor& labels) {
  return torch::nn::functional::cross_entropy(logits.reshape({-1, kClasses}), labels.reshape({-1}));
}

double learning_rate_at(const ModelConfig& config, std::size_t epoch_index) {
  const auto halvings = static_cast<double>(epoch_index / config.training.lr_halve_every);
  return config.training.learning_rate * std::pow(0.5, halvings);
}

// Epochs may be extended on resume; every other field must match the folder's config.
bool same_but_epochs(ModelConfig a, ModelConfig b) {
  a.training.epochs = b.training.epochs;
  return a == b;
}

struct Validation {
  double loss = 0;
  double mean_ap = 0;
  std::array<double, 5> ap{};
};

std::vector<std::size_t> validation_positions(std::size_t split_size, std::size_t wanted) {
  std::vector<std::size_t> positions;
  if (wanted == 0 || wanted >= split_size) {
    positions.resize(split_size);
    std::iota(positions.begin(), positions.end(), std::size_t{0});
    return positions;
  }
  for (std::size_t i = 0; i < wanted; ++i) positions.push_back(i * split_size / wanted);  // evenly spread
  return positions;
}

// Probabilities of `positions` in order (eval mode, no augmentation), and the labels the loader took.
struct Inference {
  std::vector<float> probabilities;  // n x 30 x 5
  std::vector<data::Action> labels;  // n x 30
  double loss = 0;
};
Inference infer(ActionNet& net, const data::DatasetReader& dataset, const std::string& split, const ModelConfig& config,
                std::vector<std::size_t> positions, predictor::MapCache& maps, predictor::LabelSource labels,
                std::size_t batch_size, std::size_t workers, const std::function<void(std::size_t)>& done = {}) {
  predictor::LoaderOptions loader_options;
  loader_options.batch_size = batch_size;
  loader_options.workers = workers;
  loader_options.labels = labels;
  const std::size_t count = positions.size();
  BatchLoader loader(dataset, split, config.raster_spec(), std::move(positions), loader_options, maps);
  Inference result;
  result.probabilities.reserve(count * kSteps * kClasses);
  result.labels.reserve(count * kSteps);
  net->eval();
  torch::NoGradGuard no_grad;
  double loss_sum = 0;
  std::size_t seen = 0;
  while (std::optional<Batch> batch = loader.next()) {
    const torch::Tensor logits = net->forward(input_tensor(*batch, config));
    const torch::Tensor label = label_tensor(*batch);
    loss_sum += step_loss(logits, label).item<double>() * static_cast<double>(batch->size);
    const torch::Tensor probabilities = torch::softmax(logits, -1).contiguous();
    const float* p = probabilities.data_ptr<float>();
    result.probabilities.insert(result.probabilities.end(), p, p + probabilities.numel());
    for (std::int64_t value : batch->labels) result.labels.push_back(static_cast<data::Action>(value));
    seen += batch->size;
    if (done) done(seen);
    loader.recycle(std::move(*batch));
  }
  result.loss = seen == 0 ? 0 : loss_sum / static_cast<double>(seen);
  return result;
}

// Positions of `split` whose map key starts with none of `prefixes` (all of them without prefixes).
std::vector<std::size_t> positions_outside_maps(const data::DatasetReader& dataset, const std::string& split,
                                                const std::vector<std::string>& prefixes) {
  std::vector<std::size_t> kept;
  std::size_t position = 0;
  const auto excluded = [&](const std::string& key) {
    return std::ranges::any_of(prefixes, [&](const std::string& prefix) { return key.starts_with(prefix); });
  };
  if (prefixes.empty()) {
    kept.resize(dataset.size(split));
    std::iota(kept.begin(), kept.end(), std::size_t{0});
    return kept;
  }
  dataset.for_each(split, [&](const data::Sample& s) {
    if (!excluded(s.map_key)) kept.push_back(position);
    ++position;
  });
  return kept;
}

// Up to `wanted` of `allowed` (positions of the validation split), evenly spread.
std::vector<std::size_t> validation_subset(const std::vector<std::size_t>& allowed, std::size_t wanted) {
  std::vector<std::size_t> positions;
  for (std::size_t i : validation_positions(allowed.size(), wanted)) positions.push_back(allowed[i]);
  return positions;
}

// The training split's sampling weights with the samples outside the subset (TrainOptions) set to 0.
std::vector<double> subset_weights(const data::DatasetReader& dataset, const TrainOptions& options) {
  const std::vector<double> all = dataset.sampling_weights(options.train_split);
  std::vector<double> weights(all.size(), 0.0);
  std::size_t count = 0;
  for (std::size_t i : positions_outside_maps(dataset, options.train_split, options.exclude_map_prefixes)) {
    if (i % options.train_every != 0) continue;
    weights[i] = all[i];
    ++count;
  }
  if (count == 0)
    throw ConfigError(fmt::format("train: --train-every {} and --exclude-maps leave no sample of split \"{}\" of {}",
                                  options.train_every, options.train_split, options.dataset.string()));
  return weights;
}

Validation validate(ActionNet& net, const data::DatasetReader& dataset, const TrainOptions& options,
                    const ModelConfig& config, predictor::MapCache& maps, std::vector<std::size_t> positions) {
  Inference inference = infer(net, dataset, options.val_split, config, positions, maps, options.labels,
                              config.training.batch_size, config.training.loader_workers);
  const eval::StepMetrics metrics =
      eval::score_steps(eval::ProbabilityRows{inference.probabilities, predictor::future_step_count}, inference.labels);
  Validation v;
  v.loss = inference.loss;
  v.mean_ap = metrics.mean_ap.value_or(0.0);
  for (std::size_t c = 0; c < data::action_count; ++c) v.ap[c] = metrics.classes[c].ap.value_or(0.0);
  return v;
}

std::string log_csv(const std::vector<EpochRecord>& history) {
  std::string text =
      "epoch,learning_rate,train_loss,val_loss,val_mean_ap,ap_c,ap_tl,ap_tr,ap_ll,ap_lr,samples_per_s,"
      "data_wait_share,seconds\n";
  for (const EpochRecord& r : history) {
    text += fmt::format("{},{:.6g},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.1f},{:.4f},{:.1f}\n",
                        r.epoch, r.learning_rate, r.train_loss, r.val_loss, r.val_mean_ap, r.val_ap[0], r.val_ap[1],
                        r.val_ap[2], r.val_ap[3], r.val_ap[4], r.samples_per_s, r.data_wait_share, r.seconds);
  }
  return text;
}

// Reads log.csv back on resume (only the rows of epochs the checkpoint has).
std::vector<EpochRecord> read_log_csv(const fs::path& path, std::size_t epochs_done) {
  std::vector<EpochRecord> history;
  if (!fs::exists(path)) return history;
  std::istringstream lines(read_file(path));
  std::string line;
  std::getline(lines, line);  // header
  long line_number = 1;
  while (std::getline(lines, line) && history.size() < epochs_done) {
    ++line_number;
    EpochRecord r;
    std::istringstream fields(line);
    std::string field;
    std::vector<double> values;
    while (std::getline(fields, field, ',')) {
      try {
        values.push_back(std::stod(field));
      } catch (const std::exception&) {
        throw InputError(path.string(), line_number, "not a number in the training log");
      }
    }
    if (values.size() != 13) throw InputError(path.string(), line_number, "expected 13 columns in the training log");
    r.epoch = static_cast<std::size_t>(values[0]);
    r.learning_rate = values[1];
    r.train_loss = values[2];
    r.val_loss = values[3];
    r.val_mean_ap = values[4];
    for (std::size_t c = 0; c < 5; ++c) r.val_ap[c] = values[5 + c];
    r.samples_per_s = values[10];
    r.data_wait_share = values[11];
    r.seconds = values[12];
    history.push_back(r);
  }
  return history;
}

void write_curves(const std::vector<EpochRecord>& history, const fs::path& path) {
  render::LineChart loss{"Loss (per-step cross entropy)", "epoch", "loss", {}};
  render::LineChart map{"Validation mAP", "epoch", "mean AP", {}};
  render::ChartSeries train{"train", {}, {}};
  render::ChartSeries val{"validation", {}, {}};
  render::ChartSeries mean_ap{"validation mAP", {}, {}};
  for (const EpochRecord& r : history) {
    train.x.push_back(static_cast<double>(r.epoch));
    train.y.push_back(r.train_loss);
    val.x.push_back(static_cast<double>(r.epoch));
    val.y.push_back(r.val_loss);
    mean_ap.x.push_back(static_cast<double>(r.epoch));
    mean_ap.y.push_back(r.val_mean_ap);
  }
  loss.series = {train, val};
  map.series = {mean_ap};
  render::save_line_charts_png({loss, map}, path);
}

std::string model_json(const TrainOptions& options, const data::Manifest& manifest, const ModelConfig& config,
                       const std::vector<EpochRecord>& history, double train_seconds_total) {
  nlohmann::json j = {
      {"config", config.name},
      {"dataset", fs::absolute(options.dataset).lexically_normal().string()},
      {"dataset_content_hash", fmt::format("{:016x}", manifest.content_hash)},
      {"train_split", options.train_split},
      {"val_split", options.val_split},
      {"labels", options.labels == predictor::LabelSource::truth ? "truth" : "automatic"},
      {"seed", options.seed},
      {"train_every", options.train_every},
      {"exclude_maps", options.exclude_map_prefixes},
      {"threads", options.threads},
      {"epochs_done", history.size()},
      {"train_seconds", std::round(train_seconds_total)},
      {"torch_version", TORCH_VERSION},
  };
  if (!history.empty()) {
    j["val_mean_ap"] = history.back().val_mean_ap;
    j["train_loss"] = history.back().train_loss;
  }
  return j.dump(2) + "\n";
}

// --resume with another training subset than model.json records would continue another experiment.
void check_same_subset(const TrainOptions& options) {
  const fs::path path = options.out / "model.json";
  if (!fs::exists(path)) return;  // killed before the first epoch ended: nothing recorded yet
  nlohmann::json stored;
  try {
    stored = nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string(), std::nullopt, fmt::format("not JSON: {}", e.what()));
  }
  const std::size_t every = stored.value("train_every", std::size_t{1});
  const std::vector<std::string> exclude = stored.value("exclude_maps", std::vector<std::string>{});
  if (every != options.train_every || exclude != options.exclude_map_prefixes)
    throw ConfigError(
        fmt::format("train --resume: {} was trained with --train-every {} and --exclude-maps '{}', not {} and '{}'",
                    options.out.string(), every, fmt::join(exclude, ","), options.train_every,
                    fmt::join(options.exclude_map_prefixes, ",")));
}

ModelConfig effective_config(const TrainOptions& options) {
  const fs::path folder_config = options.out / "config.json";
  ModelConfig config;
  if (!options.config.empty()) {
    config = predictor::read_model_config(options.config);
  } else if (options.resume && fs::exists(folder_config)) {
    config = predictor::read_model_config(folder_config);
  } else {
    throw ConfigError("train: --config is required (it may be left out only with --resume)");
  }
  if (options.epochs) config.training.epochs = *options.epochs;
  if (options.epoch_samples) config.training.epoch_samples = *options.epoch_samples;
  config.validate();
  return config;
}

}  // namespace

TrainResult train_model(const TrainOptions& options) {
  if (options.train_every == 0) throw ConfigError("train: --train-every must be at least 1");
  IoPaths paths;
  paths.input_folder("--data", options.dataset);
  if (!options.config.empty()) paths.input_file("--config", options.config);
  paths.output_folder("--out", options.out, FolderWrite::files_into);
  paths.check();

  const ModelConfig config = effective_config(options);
  const data::DatasetReader dataset(options.dataset);
  for (const std::string& split : {options.train_split, options.val_split}) {
    if (!dataset.has_split(split) || dataset.size(split) == 0) {
      throw ConfigError(
          fmt::format("train: dataset {} has no samples in split \"{}\"", options.dataset.string(), split));
    }
  }
  // The training subset is checked before anything is written: a refused subset leaves no model folder behind.
  const std::vector<double> weights = subset_weights(dataset, options);
  const std::vector<std::size_t> val_positions =
      validation_subset(positions_outside_maps(dataset, options.val_split, options.exclude_map_prefixes),
                        config.training.validation_samples);
  if (val_positions.empty())
    throw ConfigError(fmt::format("train: --exclude-maps leaves no sample of split \"{}\" of {}", options.val_split,
                                  options.dataset.string()));
  const fs::path checkpoint_path = options.out / "checkpoint.pt";
  if (!options.resume && fs::exists(options.out / "config.json")) {
    throw ConfigError(fmt::format("train: {} already holds a model; --resume continues it, or choose another --out",
                                  options.out.string()));
  }
  // A run killed before its first epoch ended left config.json and no checkpoint: --resume starts it over.
  const bool from_checkpoint = options.resume && fs::exists(checkpoint_path);
  if (options.resume && !from_checkpoint && !fs::exists(options.out / "config.json")) {
    throw ConfigError(fmt::format("train --resume: {} has no checkpoint.pt to continue from", options.out.string()));
  }
  if (options.resume) {
    const ModelConfig stored = predictor::read_model_config(options.out / "config.json");
    if (!same_but_epochs(stored, config)) {
      throw ConfigError(fmt::format(
          "train --resume: the configuration differs from the one {} was trained with (only training.epochs may "
          "change)",
          options.out.string()));
    }
  }
  const FolderLock lock(options.out, "trained");

  torch::set_num_threads(static_cast<int>(options.threads));
  torch::manual_seed(options.seed);
  ActionNet net(config);
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(config.training.learning_rate));
  predictor::TrainingState state;
  state.seed = options.seed;
  state.dataset_hash = dataset.manifest().content_hash;
  std::vector<EpochRecord> history;
  if (from_checkpoint) {
    const predictor::TrainingState stored = predictor::load_checkpoint(net, adam, checkpoint_path);
    if (stored.dataset_hash != state.dataset_hash) {
      throw ConfigError(fmt::format("train --resume: {} was trained on dataset {:016x}, {} is {:016x}",
                                    options.out.string(), stored.dataset_hash, options.dataset.string(),
                                    state.dataset_hash));
    }
    if (stored.seed != options.seed) {
      throw ConfigError(fmt::format("train --resume: {} was trained with --seed {}, not {}", options.out.string(),
                                    stored.seed, options.seed));
    }
    check_same_subset(options);
    state = stored;
    history = read_log_csv(options.out / "log.csv", state.epochs_done);
  } else if (!options.resume) {
    write_file_atomically(options.out / "config.json", predictor::format_model_config(config));
  }

  predictor::MapCache maps(dataset);
  TrainResult result;
  const auto run_start = Clock::now();
  double previous_seconds = 0;
  for (const EpochRecord& r : history) previous_seconds += r.seconds;
  const std::size_t epochs = config.training.epochs;
  const std::size_t epoch_samples = config.training.epoch_samples;
  for (std::size_t e = state.epochs_done; e < epochs; ++e) {
    const auto epoch_start = Clock::now();
    EpochRecord record;
    record.epoch = e + 1;
    record.learning_rate = learning_rate_at(config, e);
    for (auto& group : adam.param_groups()) {
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(record.learning_rate);
    }
    // The epoch's draw and rotations depend on (seed, epoch) only: a resumed epoch repeats them exactly.
    const std::uint64_t epoch_seed = mix(options.seed, e);
    predictor::LoaderOptions loader_options;
    loader_options.batch_size = config.training.batch_size;
    loader_options.workers = config.training.loader_workers;
    loader_options.augment = config.training.augment;
    loader_options.max_rotation_deg = config.training.max_rotation_deg;
    loader_options.seed = epoch_seed;
    loader_options.labels = options.labels;
    BatchLoader loader(dataset, options.train_split, config.raster_spec(),
                       predictor::weighted_sample_order(weights, epoch_samples, epoch_seed), loader_options, maps);
    net->train();
    double loss_sum = 0;
    std::size_t done = 0;
    auto last_report = Clock::now();
    while (std::optional<Batch> batch = loader.next()) {
      adam.zero_grad();
      const torch::Tensor loss = step_loss(net->forward(input_tensor(*batch, config)), label_tensor(*batch));
      loss.backward();
      adam.step();
      loss_sum += loss.item<double>() * static_cast<double>(batch->size);
      done += batch->size;
      loader.recycle(std::move(*batch));
      if (options.progress && (seconds_since(last_report) >= 1.0 || done == epoch_samples)) {
        last_report = Clock::now();
        const double elapsed = seconds_since(epoch_start);
        const double rate = static_cast<double>(done) / std::max(elapsed, 1e-9);
        const double remaining = static_cast<double>(epoch_samples - done + (epochs - e - 1) * epoch_samples);
        options.progress({e + 1, epochs, done, epoch_samples, loss_sum / static_cast<double>(done), rate,
                          remaining / std::max(rate, 1e-9), false});
      }
    }
    const double train_seconds = seconds_since(epoch_start);
    record.train_loss = loss_sum / static_cast<double>(std::max<std::size_t>(done, 1));
    record.samples_per_s = static_cast<double>(done) / std::max(train_seconds, 1e-9);
    record.data_wait_share = loader.wait_seconds() / std::max(train_seconds, 1e-9);
    if (options.progress) {
      options.progress({e + 1, epochs, done, epoch_samples, record.train_loss, record.samples_per_s, 0, true});
    }
    const Validation v = validate(net, dataset, options, config, maps, val_positions);
    record.val_loss = v.loss;
    record.val_mean_ap = v.mean_ap;
    record.val_ap = v.ap;
    record.seconds = seconds_since(epoch_start);
    history.push_back(record);
    state.epochs_done = e + 1;

    predictor::save_checkpoint(net, adam, state, checkpoint_path);
    predictor::save_weights(net, options.out / "weights.pt");
    write_file_atomically(options.out / "log.csv", log_csv(history));
    write_curves(history, options.out / "curves.png");
    previous_seconds += record.seconds;
    write_file_atomically(options.out / "model.json",
                          model_json(options, dataset.manifest(), config, history, previous_seconds));
    ++result.epochs_run;
    if (options.epoch_finished) options.epoch_finished(record);
    if (options.max_minutes && seconds_since(run_start) >= *options.max_minutes * 60) break;
  }
  result.history = std::move(history);
  result.train_seconds = seconds_since(run_start);
  return result;
}

predictor::Predictions predict_split(const fs::path& model, const data::DatasetReader& dataset,
                                     const std::string& split, unsigned threads, std::size_t batch_size,
                                     const std::function<void(std::size_t, std::size_t)>& progress) {
  const ModelConfig config = predictor::read_model_config(model / "config.json");
  const std::size_t count = dataset.size(split);  // ConfigError naming the known splits
  torch::set_num_threads(static_cast<int>(threads));
  ActionNet net(config);
  predictor::load_weights(net, model / "weights.pt");
  predictor::MapCache maps(dataset);
  std::vector<std::size_t> positions(count);
  std::iota(positions.begin(), positions.end(), std::size_t{0});
  Inference inference = infer(net, dataset, split, config, positions, maps, predictor::LabelSource::automatic,
                              batch_size, 1, [&](std::size_t done) {
                                if (progress) progress(done, count);
                              });
  predictor::Predictions predictions;
  predictions.header.dataset_content_hash = dataset.manifest().content_hash;
  predictions.header.split = split;
  predictions.header.source = "model:" + config.name;
  predictions.positions.resize(count);
  std::iota(predictions.positions.begin(), predictions.positions.end(), std::uint64_t{0});
  predictions.probabilities = std::move(inference.probabilities);
  return predictions;
}

std::size_t predict_dataset(const PredictOptions& options) {
  IoPaths paths;
  paths.input_folder("--model", options.model);
  paths.input_folder("--data", options.dataset);
  paths.output_file("--out", options.out);
  paths.check();
  const data::DatasetReader dataset(options.dataset);
  const predictor::Predictions predictions =
      predict_split(options.model, dataset, options.split, options.threads, options.batch_size, options.progress);
  predictor::write_predictions(predictions, options.out);
  return predictions.size();
}

}  // namespace actseq::training
