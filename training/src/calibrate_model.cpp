#include "actseq/training/calibrate_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <optional>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/folder_lock.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/data/shard.hpp"
#include "actseq/predictor/batch_loader.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/predictor/raster.hpp"

namespace actseq::training {

namespace {

namespace fs = std::filesystem;

// Positions of `split` whose map key starts with none of `prefixes`, in split order.
std::vector<std::size_t> positions_outside(const data::DatasetReader& dataset, const std::string& split,
                                           const std::vector<std::string>& prefixes) {
  std::vector<std::size_t> kept;
  if (prefixes.empty()) {
    kept.resize(dataset.size(split));
    std::iota(kept.begin(), kept.end(), std::size_t{0});
    return kept;
  }
  std::size_t position = 0;
  dataset.for_each(split, [&](const data::Sample& s) {
    if (std::ranges::none_of(prefixes, [&](const std::string& prefix) { return s.map_key.starts_with(prefix); }))
      kept.push_back(position);
    ++position;
  });
  return kept;
}

}  // namespace

CalibrateResult calibrate_locked_model(const CalibrateOptions& options, const data::DatasetReader& dataset) {
  const auto start = std::chrono::steady_clock::now();
  const predictor::ModelFolder folder(options.model);
  CalibrateResult result;
  // A folder from before hashes is taken as it is (the one way to adopt it); any other must be the set it records.
  if (!folder.has_hashes()) {
    folder.record_hashes();
    result.hashes_recorded_now = true;
  }
  predictor::Network network =
      predictor::Network::load(options.model, options.threads, predictor::CalibrationUse::refit);
  const predictor::RecordedTraining training = folder.read_recorded_training();
  std::vector<std::size_t> positions = positions_outside(dataset, options.split, training.exclude_map_prefixes);
  if (positions.empty())
    throw ConfigError(fmt::format("calibrate: split \"{}\" of {} has no sample{} to fit on", options.split,
                                  options.dataset.string(),
                                  training.exclude_map_prefixes.empty() ? "" : " outside the maps training left out"));
  const std::size_t samples = positions.size();

  predictor::MapCache maps(dataset);
  predictor::LoaderOptions loader_options;
  loader_options.batch_size = options.batch_size;
  loader_options.workers = 1;
  loader_options.labels = training.truth_labels ? predictor::LabelSource::truth : predictor::LabelSource::automatic;
  predictor::BatchLoader loader(dataset, options.split, network.raster_spec(), std::move(positions), loader_options,
                                maps);
  std::vector<float> logits;
  std::vector<data::Action> labels;
  logits.reserve(samples * predictor::future_step_count * data::action_count);
  labels.reserve(samples * predictor::future_step_count);
  std::size_t done = 0;
  while (std::optional<predictor::Batch> batch = loader.next()) {
    const std::vector<float> z = network.logits(batch->inputs, batch->size);
    logits.insert(logits.end(), z.begin(), z.end());
    for (const std::int64_t value : batch->labels) labels.push_back(static_cast<data::Action>(value));
    done += batch->size;
    if (options.progress) options.progress(done, samples);
    loader.recycle(std::move(*batch));
  }

  const predictor::CalibrationFit fit = predictor::fit_calibration(logits, labels);
  predictor::CalibrationRecord& record = result.record;
  record.calibration = fit.calibration;
  record.dataset = fs::absolute(options.dataset).lexically_normal().string();
  record.dataset_content_hash = data::to_hex(dataset.manifest().content_hash);
  record.split = options.split;
  record.labels = training.truth_labels ? "truth" : "automatic";
  record.samples = samples;
  record.pairs = fit.pairs;
  record.nll_before = fit.nll_before;
  record.nll_after = fit.nll_after;
  record.iterations = fit.iterations;
  // calibration.json first, model.json last: a kill between them leaves a calibration.json model.json does not
  // record, which every reader refuses until calibrate runs again.
  write_file_atomically(folder.calibration_file(), predictor::format_calibration(record));
  folder.check_files(predictor::FolderCheck::model_files);  // still the model it fitted: nothing changed meanwhile
  folder.record_hashes();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

CalibrateResult calibrate_model(const CalibrateOptions& options) {
  IoPaths paths;
  paths.input_folder("--data", options.dataset);
  paths.output_folder("--model", options.model, FolderWrite::files_into);
  paths.check();
  if (!fs::is_directory(options.model))
    throw ConfigError(fmt::format("calibrate: --model {} is not a model folder", options.model.string()));
  const data::DatasetReader dataset(options.dataset);
  if (!dataset.has_split(options.split) || dataset.size(options.split) == 0)
    throw ConfigError(
        fmt::format("calibrate: dataset {} has no samples in split \"{}\"", options.dataset.string(), options.split));
  const FolderLock lock(options.model, "calibrated");
  return calibrate_locked_model(options, dataset);
}

}  // namespace actseq::training
