// The calibration of a trained network's probabilities: one temperature and a logit bias per class, shared by the
// 30 future steps (p = softmax(z / T + b) per step), fitted to a validation split's logits by minimising their
// negative log-likelihood, and its file calibration.json in the model folder (model_folder.hpp). Plain C++ (no
// LibTorch), so the fit is tested under the sanitizers; Network (network.hpp) applies it.
//
// calibration.json:
//   {"method": "temperature + class bias",
//    "temperature": 1.18, "bias": {"c": 0.61, "tl": 0.05, "tr": 0.02, "ll": -0.41, "lr": -0.27},
//    "fitted_on": {"dataset": "/abs/out/dataset-s9", "dataset_content_hash": "682f6282fc53681e", "split": "val",
//                  "labels": "automatic", "samples": 18031, "pairs": 540930},
//    "nll_before": 0.41, "nll_after": 0.33, "iterations": 7}
// Only "temperature" and "bias" change predictions; the rest says where they come from. The biases are centred
// (they sum to 0: adding one constant to every class's logit changes nothing).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "actseq/data/action.hpp"

namespace actseq::predictor {

struct Calibration {
  double temperature = 1.0;                       // > 0; above 1 softens, below 1 sharpens
  std::array<double, data::action_count> bias{};  // added to the logit of c, tl, tr, ll, lr after the division
  bool operator==(const Calibration&) const = default;
};

// Where a calibration was fitted and how much it helped: calibration.json's other fields.
struct CalibrationRecord {
  Calibration calibration;
  std::string dataset;               // absolute path, for the reader
  std::string dataset_content_hash;  // 16 hex digits
  std::string split;
  std::string labels;  // "automatic" or "truth": the labels the NLL was taken against
  std::uint64_t samples = 0;
  std::uint64_t pairs = 0;  // (sample, step) pairs: samples x 30
  double nll_before = 0;    // mean per-pair negative log-likelihood, uncalibrated
  double nll_after = 0;
  std::uint64_t iterations = 0;  // Newton steps of the fit
};

struct CalibrationFit {
  Calibration calibration;
  double nll_before = 0;
  double nll_after = 0;
  std::size_t pairs = 0;
  std::size_t iterations = 0;
};

// The calibration of lowest mean NLL on `logits` (pairs x 5 floats, the network's raw outputs) against `labels`
// (one per pair): Newton's method with a backtracking line search in double on the convex problem in (1 / T, b),
// summed in a fixed order, so the result follows from the inputs alone. A tiny ridge on b and 1 / T - 1 (1e-6 per
// pair) keeps the fit finite where the labels would push it to infinity (a class that never occurs). ConfigError for no
// pairs, mismatched sizes or a non-finite logit.
CalibrationFit fit_calibration(std::span<const float> logits, std::span<const data::Action> labels);

// Mean per-pair NLL of softmax(z / T + b) against `labels`.
double calibrated_nll(const Calibration& calibration, std::span<const float> logits,
                      std::span<const data::Action> labels);

// softmax(z / T + b) of every pair of `logits` (pairs x 5) into `probabilities` (same size), in double, rounded
// to float. InternalError when the sizes differ.
void calibrated_probabilities(const Calibration& calibration, std::span<const float> logits,
                              std::span<float> probabilities);

// ConfigError naming `source` unless the temperature is finite in [0.01, 100] and every bias finite in [-50, 50].
void validate_calibration(const Calibration& calibration, const std::string& source);

// Strict reading (unknown or duplicate keys, wrong types, a missing class: InputError naming `source`), then
// validate_calibration. format_calibration writes every field; parse(format(r)) == r.
CalibrationRecord parse_calibration(std::string_view json_text, const std::string& source);
CalibrationRecord read_calibration(const std::filesystem::path& path);
std::string format_calibration(const CalibrationRecord& record);

}  // namespace actseq::predictor
