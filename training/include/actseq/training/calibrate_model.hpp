// Fitting a trained model's calibration (predictor/calibration.hpp) on a dataset split and storing it in the model
// folder as calibration.json with model.json's hashes rewritten (`actseq calibrate`, and the end of `actseq train`).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

#include "actseq/data/dataset.hpp"
#include "actseq/predictor/calibration.hpp"

namespace actseq::training {

struct CalibrateOptions {
  std::filesystem::path model;
  std::filesystem::path dataset;
  std::string split = "val";
  unsigned threads = 2;
  std::size_t batch_size = 64;
  std::function<void(std::size_t done, std::size_t total)> progress;  // samples predicted so far, of all
};

struct CalibrateResult {
  predictor::CalibrationRecord record;  // what calibration.json now holds
  bool hashes_recorded_now = false;     // the folder had none: its config.json and weights.pt were taken as they were
  double seconds = 0;
};

// Locks the model folder, checks config.json and weights.pt against model.json (a folder without hashes is taken
// as it is: the way to adopt one), predicts the logits of every sample of the split outside the maps model.json
// says training left out, against the labels it learnt (automatic or SUMO truth), fits the calibration, writes
// calibration.json and then model.json with the hashes of all three. ConfigError for a split without samples, or
// that the left-out maps empty; InputError naming the file for a folder whose files do not match model.json.
CalibrateResult calibrate_model(const CalibrateOptions& options);

// The same, for a caller that holds the folder's lock and has checked the paths (train_model at its end).
CalibrateResult calibrate_locked_model(const CalibrateOptions& options, const data::DatasetReader& dataset);

}  // namespace actseq::training
