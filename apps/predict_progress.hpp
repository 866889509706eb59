// Progress of a model predicting a split, on stderr (actseq predict, actseq eval --model, actseq calibrate): every
// 5,000 samples and at the end; one line rewritten in place on a terminal, one line per report otherwise (a log
// file stays readable). And the note of a model without calibration.
#pragma once

#include <fmt/format.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <functional>
#include <string>

namespace actseq::cli {

inline std::function<void(std::size_t done, std::size_t total)> predict_progress_printer() {
  constexpr std::size_t kReportEvery = 5000;
  const bool terminal = isatty(fileno(stderr)) != 0;
  return [terminal, last_reported = std::size_t{0}](std::size_t done, std::size_t total) mutable {
    if (done != total && done - last_reported < kReportEvery) return;
    last_reported = done;
    fmt::print(stderr, "{}predict: {}/{} samples{}", terminal ? "\r" : "", done, total,
               terminal && done != total ? "" : "\n");
  };
}

// The one line saying a model has no calibration to apply (Network::calibration_note), on stderr.
inline void print_model_note(const std::string& line) { fmt::print(stderr, "actseq: note: {}\n", line); }

}  // namespace actseq::cli
