// What a calibration fit says on stdout, the same for `actseq train` (at its end) and `actseq calibrate`.
#pragma once

#include <fmt/format.h>

#include <string>

#include "actseq/training/calibrate_model.hpp"

namespace actseq::cli {

inline void print_calibration(const training::CalibrateResult& result, const std::string& model) {
  const predictor::CalibrationRecord& r = result.record;
  const auto& b = r.calibration.bias;
  if (result.hashes_recorded_now)
    fmt::print("{}: model.json had no content hashes: recorded those of config.json and weights.pt as they are\n",
               model);
  fmt::print(
      "calibration of {} on {} samples of split {}: temperature {:.3f}, bias c {:+.3f} tl {:+.3f} tr {:+.3f} "
      "ll {:+.3f} lr {:+.3f}; NLL per step {:.4f} -> {:.4f} ({:.1f} s)\n",
      model, r.samples, r.split, r.calibration.temperature, b[0], b[1], b[2], b[3], b[4], r.nll_before, r.nll_after,
      result.seconds);
}

}  // namespace actseq::cli
