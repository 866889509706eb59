#include "actseq/training/train_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <span>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/file_set.hpp"
#include "actseq/core/folder_lock.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/predictor/predictions.hpp"
#include "actseq/predictor/process_group.hpp"
#include "actseq/predictor/raster.hpp"
#include "actseq/predictor/sampling.hpp"
#include "actseq/predictor/trainer.hpp"
#include "actseq/render/line_chart.hpp"
#include "actseq/training/calibrate_model.hpp"
#include "actseq/training/data_parallel.hpp"

namespace actseq::training {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The journal of an epoch's file set in the model folder (core/file_set.hpp).
constexpr const char* kEpochJournal = ".epoch-commit";
using predictor::Batch;
using predictor::BatchLoader;
using predictor::ModelConfig;
using predictor::ModelFolder;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// splitmix64: independent seeds per epoch from one run seed.
std::uint64_t mix(std::uint64_t seed, std::uint64_t salt) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (salt + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double learning_rate_at(const ModelConfig& config, std::size_t epoch_index) {
  const std::size_t halvings = epoch_index / config.training.lr_halve_every;  // whole periods only
  return config.training.learning_rate * std::pow(0.5, static_cast<double>(halvings));
}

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
      {"torch_version", predictor::torch_version()},
  };
  if (options.world.size > 1) j["world_size"] = options.world.size;  // one process records none (as before)
  if (!history.empty()) {
    j["val_mean_ap"] = history.back().val_mean_ap;
    j["train_loss"] = history.back().train_loss;
  }
  return j.dump(2) + "\n";
}

// One epoch's files as one set (core/file_set.hpp): checkpoint.pt, weights.pt, log.csv, curves.png and model.json
// (hashing the new weights) replace the old ones together, and calibration.json (fitted for the old weights) goes.
// A kill or a full disk anywhere leaves the previous epoch's set, or a journal that the next run finishes.
void commit_epoch_files(const ModelFolder& folder, predictor::Trainer& trainer, const predictor::TrainingState& state,
                        const std::vector<EpochRecord>& history, const std::string& facts) {
  const auto name = [](const fs::path& file) { return file.filename().string(); };
  FileSetCommit epoch(folder.root(), kEpochJournal);
  const fs::path weights = epoch.stage(name(folder.weights_file()));
  trainer.save(epoch.stage(name(folder.checkpoint_file())), weights, state);
  write_file_atomically(epoch.stage(name(folder.log_file())), predictor::format_training_log(history));
  write_curves(history, epoch.stage(name(folder.curves_file())));
  epoch.remove(name(folder.calibration_file()));
  write_file_atomically(epoch.stage(name(folder.record_file())),
                        folder.record_text(facts, {{name(folder.weights_file()), weights},
                                                   {name(folder.calibration_file()), fs::path()}}));
  epoch.commit();
}

// Runs `step` on this rank, then tells every rank whether all of them succeeded: a step that fails on one rank
// (which reports its own error) stops the others with an ExternalError instead of a hang in the next sum.
template <typename Step>
void together(predictor::ProcessGroup* ranks, Step&& step) {
  if (ranks == nullptr) {
    step();
    return;
  }
  std::exception_ptr failure;
  try {
    step();
  } catch (...) {
    failure = std::current_exception();
  }
  const bool all_succeeded = ranks->all(failure == nullptr);
  if (failure) std::rethrow_exception(failure);
  if (!all_succeeded)
    throw ExternalError(fmt::format("train: rank {} of {} stops: another rank failed (its output says why)",
                                    ranks->rank(), ranks->size()));
}

// A resumed run continues with the world size it started with: a data-parallel run's dropout masks and BatchNorm
// statistics depend on how the global batch is split. model.json without "world_size" was trained in one process.
void check_resumed_world(const ModelFolder& folder, const TrainOptions& options) {
  if (!options.resume || !fs::exists(folder.record_file())) return;
  const nlohmann::json record = nlohmann::json::parse(read_file(folder.record_file()), nullptr, false);
  if (!record.is_object()) return;  // ModelFolder::check_resumed_run names a malformed model.json
  std::uint64_t recorded = 1;
  if (const auto it = record.find("world_size"); it != record.end()) {
    if (!it->is_number_unsigned())
      throw InputError(folder.record_file().string(), std::nullopt, "\"world_size\": expected a whole number");
    recorded = it->get<std::uint64_t>();
  }
  if (recorded != options.world.size)
    throw ConfigError(fmt::format(
        "train --resume: {} was trained over {} process(es), not {} (the dropout masks and BatchNorm statistics "
        "depend on the world size)",
        options.out.string(), recorded, options.world.size));
}

ModelConfig effective_config(const TrainOptions& options, const ModelFolder& folder) {
  ModelConfig config;
  if (!options.config.empty()) {
    config = predictor::read_model_config(options.config);
  } else if (options.resume && fs::exists(folder.config_file())) {
    config = folder.read_config();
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

  // A data-parallel run joins its ranks first, so a step that fails on one rank stops the others (together()).
  std::optional<predictor::ProcessGroup> group;
  if (options.world.size > 1) group.emplace(options.world);
  predictor::ProcessGroup* const ranks = group ? &*group : nullptr;
  const bool writer = options.world.rank == 0;  // only rank 0 writes the model folder

  const ModelFolder folder(options.out);
  ModelConfig config;
  std::optional<data::DatasetReader> dataset_reader;
  std::vector<double> weights;
  std::vector<std::size_t> val_positions;
  together(ranks, [&] {
    config = effective_config(options, folder);
    check_world_divides(config, options.world.size);
    check_resumed_world(folder, options);
    dataset_reader.emplace(options.dataset);
    for (const std::string& split : {options.train_split, options.val_split}) {
      if (!dataset_reader->has_split(split) || dataset_reader->size(split) == 0) {
        throw ConfigError(
            fmt::format("train: dataset {} has no samples in split \"{}\"", options.dataset.string(), split));
      }
    }
    // The training subset is checked before anything is written: a refused subset leaves no model folder behind.
    weights = subset_weights(*dataset_reader, options);
    val_positions =
        validation_subset(positions_outside_maps(*dataset_reader, options.val_split, options.exclude_map_prefixes),
                          config.training.validation_samples);
    if (val_positions.empty())
      throw ConfigError(fmt::format("train: --exclude-maps leaves no sample of split \"{}\" of {}", options.val_split,
                                    options.dataset.string()));
  });
  const data::DatasetReader& dataset = *dataset_reader;
  std::optional<FolderLock> lock;
  bool from_checkpoint = false;
  together(ranks, [&] {
    if (!writer) return;
    // A run killed while committing an epoch's files left a journal: finish that epoch's set before reading it.
    if (fs::exists(fs::symlink_status(options.out / kEpochJournal))) {
      const FolderLock finishing(options.out, "trained");
      complete_file_set(options.out, kEpochJournal);
    }
    from_checkpoint = folder.check_training_start(options.resume, config);
    lock.emplace(options.out, "trained");
  });
  if (ranks != nullptr) {  // rank 0's answer for every rank: the others do not look at the folder before it does
    double resumes = from_checkpoint ? 1 : 0;
    ranks->sum(std::span<double>(&resumes, 1));
    from_checkpoint = resumes > 0;
  }

  predictor::Trainer trainer(config, options.seed, options.threads);
  predictor::TrainingState state;
  state.seed = options.seed;
  state.dataset_hash = dataset.manifest().content_hash;
  std::vector<EpochRecord> history;
  together(ranks, [&] {
    if (from_checkpoint) {
      const predictor::TrainingState stored = trainer.resume(folder);
      folder.check_resumed_run(
          stored, {options.dataset, state.dataset_hash, options.seed, options.train_every, options.exclude_map_prefixes,
                   options.labels == predictor::LabelSource::truth, options.threads});
      state = stored;
      history = folder.read_log(state.epochs_done);
    } else if (!options.resume && writer) {
      folder.write_config(config);
    }
  });
  if (ranks != nullptr) trainer.distribute(*ranks);

  if (const std::string note = predictor::missing_signals_note(dataset, config.raster_spec());
      options.notice && writer && !note.empty())
    options.notice(note);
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
    trainer.set_learning_rate(record.learning_rate);
    // The epoch's draw and rotations depend on (seed, epoch) only: a resumed epoch repeats them exactly.
    const std::uint64_t epoch_seed = mix(options.seed, e);
    std::vector<std::size_t> order = predictor::weighted_sample_order(weights, epoch_samples, epoch_seed);
    predictor::LoaderOptions loader_options;
    loader_options.batch_size = config.training.batch_size;
    if (ranks != nullptr) {
      // This rank's share of each global batch, rotated as the whole order's entries are; its own dropout masks.
      loader_options.batch_size /= ranks->size();
      loader_options.rotation_positions =
          rank_share(order.size(), config.training.batch_size, ranks->rank(), ranks->size());
      std::vector<std::size_t> share;
      share.reserve(loader_options.rotation_positions.size());
      for (const std::size_t k : loader_options.rotation_positions) share.push_back(order[k]);
      order = std::move(share);
      trainer.reseed(mix(epoch_seed, ranks->rank()));
    }
    loader_options.workers = config.training.loader_workers;
    loader_options.augment = config.training.augment;
    loader_options.max_rotation_deg = config.training.max_rotation_deg;
    loader_options.seed = epoch_seed;
    loader_options.labels = options.labels;
    BatchLoader loader(dataset, options.train_split, config.raster_spec(), std::move(order), loader_options, maps);
    auto last_report = Clock::now();
    const std::size_t global_batches = (epoch_samples + config.training.batch_size - 1) / config.training.batch_size;
    const predictor::EpochLoss loss = trainer.train_epoch(
        loader,
        [&](std::size_t done, double mean_loss) {
          if (!options.progress || !writer || (seconds_since(last_report) < 1.0 && done != epoch_samples)) return;
          last_report = Clock::now();
          const double elapsed = seconds_since(epoch_start);
          const double rate = static_cast<double>(done) / std::max(elapsed, 1e-9);
          const double remaining = static_cast<double>(epoch_samples - done + (epochs - e - 1) * epoch_samples);
          options.progress(
              {e + 1, epochs, done, epoch_samples, mean_loss, rate, remaining / std::max(rate, 1e-9), false});
        },
        global_batches);
    const double train_seconds = seconds_since(epoch_start);
    record.train_loss = loss.mean_loss;
    record.samples_per_s = static_cast<double>(loss.samples) / std::max(train_seconds, 1e-9);
    record.data_wait_share = loader.wait_seconds() / std::max(train_seconds, 1e-9);
    state.epochs_done = e + 1;
    // Rank 0 validates and commits the epoch while the others wait for it at the end of together().
    together(ranks, [&] {
      if (!writer) return;
      if (options.progress) {
        options.progress(
            {e + 1, epochs, loss.samples, epoch_samples, record.train_loss, record.samples_per_s, 0, true});
      }
      predictor::LoaderOptions val_options;
      val_options.batch_size = config.training.batch_size;
      val_options.workers = config.training.loader_workers;
      val_options.labels = options.labels;
      BatchLoader val_loader(dataset, options.val_split, config.raster_spec(), val_positions, val_options, maps);
      const predictor::Validation v = trainer.validate(val_loader);
      record.val_loss = v.loss;
      record.val_mean_ap = v.mean_ap;
      record.val_ap = v.ap;
      record.seconds = seconds_since(epoch_start);
      history.push_back(record);
      previous_seconds += record.seconds;
      commit_epoch_files(folder, trainer, state, history,
                         model_json(options, dataset.manifest(), config, history, previous_seconds));
    });
    ++result.epochs_run;
    if (options.epoch_finished && writer) options.epoch_finished(record);
    // Rank 0's clock decides for every rank, so they stop after the same epoch.
    double stop = writer && options.max_minutes && seconds_since(run_start) >= *options.max_minutes * 60 ? 1 : 0;
    if (ranks != nullptr) ranks->sum(std::span<double>(&stop, 1));
    if (stop > 0) break;
  }
  result.train_seconds = seconds_since(run_start);
  // The calibration of the final weights, on every validation sample outside the excluded maps (calibration.hpp).
  if (options.calibrate && writer && !history.empty() &&
      (result.epochs_run > 0 || !fs::exists(folder.calibration_file()))) {
    CalibrateOptions calibrate;
    calibrate.model = options.out;
    calibrate.dataset = options.dataset;
    calibrate.split = options.val_split;
    calibrate.threads = options.threads;
    result.calibration = calibrate_locked_model(calibrate, dataset);
  }
  result.history = std::move(history);
  return result;
}

predictor::Predictions predict_split(const fs::path& model, const data::DatasetReader& dataset,
                                     const std::string& split, unsigned threads, std::size_t batch_size,
                                     const std::function<void(std::size_t, std::size_t)>& progress,
                                     predictor::CalibrationUse calibration,
                                     const std::function<void(const std::string&)>& notice) {
  predictor::Network network = predictor::Network::load(model, threads, calibration);
  if (notice && !network.calibration_note().empty()) notice(network.calibration_note());
  if (const std::string note = predictor::missing_signals_note(dataset, network.raster_spec()); notice && !note.empty())
    notice(note);
  const std::size_t count = dataset.size(split);  // ConfigError naming the known splits
  predictor::MapCache maps(dataset);
  std::vector<std::size_t> positions(count);
  std::iota(positions.begin(), positions.end(), std::size_t{0});
  predictor::LoaderOptions loader_options;
  loader_options.batch_size = batch_size;
  loader_options.workers = 1;
  BatchLoader loader(dataset, split, network.raster_spec(), std::move(positions), loader_options, maps);
  predictor::Predictions predictions;
  predictions.header.dataset_content_hash = dataset.manifest().content_hash;
  predictions.header.split = split;
  predictions.header.source = "model:" + network.name();
  predictions.positions.resize(count);
  std::iota(predictions.positions.begin(), predictions.positions.end(), std::uint64_t{0});
  predictions.probabilities.reserve(count * predictor::future_step_count * data::action_count);
  std::size_t done = 0;
  while (std::optional<Batch> batch = loader.next()) {
    const std::vector<float> probabilities = network.predict(batch->inputs, batch->size);
    predictions.probabilities.insert(predictions.probabilities.end(), probabilities.begin(), probabilities.end());
    done += batch->size;
    if (progress) progress(done, count);
    loader.recycle(std::move(*batch));
  }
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
      predict_split(options.model, dataset, options.split, options.threads, options.batch_size, options.progress,
                    options.calibration, options.notice);
  predictor::write_predictions(predictions, options.out);
  return predictions.size();
}

}  // namespace actseq::training
