// Training the action-sequence network on a dataset, and predicting with a trained one (`actseq train`, `actseq
// predict`): the option checks, the training subset and the epoch loop with its progress, over predictor_torch's
// ModelFolder, Trainer and Network, and render's learning curves.
//
// The model folder a run writes and its files are predictor/model_folder.hpp's, the network's step is
// predictor/trainer.hpp's and inference is predictor/network.hpp's; this file keeps the options, the training subset
// and the epoch loop with its progress.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/predictor/batch_loader.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/predictor/predictions.hpp"
#include "actseq/predictor/process_group.hpp"
#include "actseq/training/calibrate_model.hpp"

namespace actseq::training {

using predictor::EpochRecord;  // a row of log.csv (predictor/model_folder.hpp)

struct TrainProgress {
  std::size_t epoch = 0;  // 1-based
  std::size_t epochs = 0;
  std::size_t samples_done = 0;  // in this epoch
  std::size_t epoch_samples = 0;
  double loss = 0;  // running mean of this epoch
  double samples_per_s = 0;
  double eta_s = 0;  // to the end of the whole run
  bool validating = false;
};

struct TrainOptions {
  std::filesystem::path dataset;
  std::filesystem::path config;  // may be empty with resume: the folder's config is used
  std::filesystem::path out;
  bool resume = false;
  std::uint64_t seed = 1;
  unsigned threads = 2;                      // torch::set_num_threads
  std::optional<std::size_t> epochs;         // overrides the config's training.epochs
  std::optional<std::size_t> epoch_samples;  // overrides training.epoch_samples
  std::optional<double> max_minutes;         // stop after the first epoch that ends past this training time
  std::string train_split = "train";
  std::string val_split = "val";
  // The training subset (the paper's dataset-scale study, leave-one-scenario-out): every train_every-th sample of
  // the train split in index order ("subsampling by skipping"; the epoch length and the sample weights stay the
  // same, so a smaller subset is drawn more often), without the samples whose map key starts with one of
  // exclude_map_prefixes (those leave the validation split too). Both are recorded in model.json; --resume refuses
  // other values.
  std::size_t train_every = 1;
  std::vector<std::string> exclude_map_prefixes;
  predictor::LabelSource labels = predictor::LabelSource::automatic;
  // At the end, fit calibration.json on every sample of val_split outside exclude_map_prefixes (calibrate_model.hpp),
  // when this call trained an epoch or the folder has none.
  bool calibrate = true;
  // A data-parallel run (data_parallel.hpp): every rank calls train_model with the same options and its own rank;
  // rank 0 alone writes the folder, validates, calibrates and reports progress. Size 1: a plain run.
  predictor::WorldSpec world;
  std::function<void(const TrainProgress&)> progress;      // about once a second, and at each epoch's end
  std::function<void(const EpochRecord&)> epoch_finished;  // after the epoch's files are written
  std::function<void(const std::string& line)> notice;     // once: the config draws signals the dataset lacks
};

struct TrainResult {
  std::vector<EpochRecord> history;            // every epoch of the folder, resumed ones included
  std::size_t epochs_run = 0;                  // by this call
  double train_seconds = 0;                    // by this call, the calibration excluded
  std::optional<CalibrateResult> calibration;  // fitted at the end of this call
};

// ConfigError before any work for: a folder that already holds a model without resume (or resume without a
// checkpoint), a config that differs from the folder's, another dataset than the checkpoint's, a dataset without
// the splits, an output inside the dataset, a subset that leaves no training or validation sample, a resume with
// another subset. The folder is locked while training.
TrainResult train_model(const TrainOptions& options);

struct PredictOptions {
  std::filesystem::path model;
  std::filesystem::path dataset;
  std::string split = "test";
  std::filesystem::path out;  // preds.bin (predictor/predictions.hpp)
  unsigned threads = 2;
  std::size_t batch_size = 64;
  // The folder's calibration.json applied (default), or the plain softmax (--no-calibration).
  predictor::CalibrationUse calibration = predictor::CalibrationUse::apply;
  std::function<void(std::size_t done, std::size_t total)> progress;
  std::function<void(const std::string& line)> notice;  // once: no calibration to apply; no signal states to draw
};

// Probabilities for every sample of the split, in order, written atomically. Returns the sample count.
std::size_t predict_dataset(const PredictOptions& options);

// The same in memory (for `actseq eval --model`): source "model:" + Network::name() ("model:cpu+calibration" when
// calibrated), the dataset's content hash. `notice` gets Network::calibration_note() when there is one, and
// predictor::missing_signals_note when the model draws traffic lights the dataset does not record.
predictor::Predictions predict_split(const std::filesystem::path& model, const data::DatasetReader& dataset,
                                     const std::string& split, unsigned threads = 2, std::size_t batch_size = 64,
                                     const std::function<void(std::size_t done, std::size_t total)>& progress = {},
                                     predictor::CalibrationUse calibration = predictor::CalibrationUse::apply,
                                     const std::function<void(const std::string& line)>& notice = {});

}  // namespace actseq::training
