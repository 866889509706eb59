// The labeler measured against SUMO ground truth: whole tracks and Argoverse-like 5 s windows, per noise level.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "actseq/data/window.hpp"
#include "actseq/eval/label_scores.hpp"
#include "actseq/eval/metrics.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/sim/noise.hpp"
#include "actseq/sim/run_batch.hpp"
#include "actseq/sim/run_folder.hpp"

namespace actseq::studies {

struct LabelerCheckOptions {
  std::vector<double> noise_levels_m{0.0, 0.3, 0.6, 1.0};
  // The recording noise at a level s: white noise sigma s, the drifting bias scaled by s / 0.3 from the
  // reference below, dropped samples as below (none at level 0, which is the clean recording).
  sim::NoiseParams reference_noise{};  // DESIGN.md's detector model at 0.3 m
  data::WindowSpec window{};           // 5 s windows, stride `window.stride_steps`
  labeler::LabelerParams labeler{};
  unsigned threads = 0;              // 0 = all cores
  std::size_t failure_examples = 8;  // kept per noise level, for pictures

  void validate() const;
};

sim::NoiseParams noise_at_level(const sim::NoiseParams& reference, double sigma_m);

// A window the labeler got wrong, with what is needed to draw it.
struct FailureExample {
  std::string kind;    // "rejected" or "sequence"
  std::string run;     // run folder name
  data::Track window;  // the noisy samples the labeler saw
  labeler::TrackLabels labels;
  std::vector<data::Action> truth;  // one per window sample
};

struct NoiseLevelReport {
  double sigma_m = 0;
  sim::NoiseParams noise;
  eval::StepScores window_steps;
  eval::StepScores track_steps;
  eval::UnitCounts windows;
  eval::UnitCounts tracks;
  eval::BoundaryErrors lane_change_boundaries_s;  // windows, ll and lr pooled, seconds (labeler - truth)
  eval::WindowErrorAnatomy anatomy;
  std::vector<FailureExample> failures;
};

struct LabelerCheckReport {
  std::string scenario;
  std::vector<std::uint64_t> seeds;
  std::size_t vehicles = 0;
  std::vector<NoiseLevelReport> levels;
};

using CheckProgress = std::function<void(const std::string& message)>;

// Adds noise per level to each run's noise-free recording (seeded by the run's noise seed), labels whole tracks
// and every 5 s window on its own, and compares with the truth. Deterministic for any thread count.
LabelerCheckReport check_labeler(const std::vector<sim::TruthRun>& runs, const LabelerCheckOptions& options,
                                 const CheckProgress& progress = {});

// report.json layout: per level per_step_accuracy, precision/recall/f1 keyed by c,tl,tr,ll,lr, ordered_exact_match,
// boundary_error_s {median,p90} of |error| for lane-change starts and ends, unlabelable {fraction, reasons}.
nlohmann::json to_json(const LabelerCheckReport& report, const LabelerCheckOptions& options);
std::string to_markdown(const LabelerCheckReport& report, const LabelerCheckOptions& options);

// What `actseq sim check-labeler` does: simulate, check, write the reports.
struct LabelerCheckStudy {
  sim::RunBatchOptions simulation;  // scenario, seeds, duration, processes at once
  LabelerCheckOptions check;
  std::filesystem::path out;  // report.json, report.md, confusion_noise_<s>.csv|png, failures/, runs/

  void validate() const;  // throws ConfigError
};

// Simulates the seeds into OUT/runs (runs already there are reused), reads them back, checks the labeler and writes
// OUT/report.json, OUT/report.md, a confusion matrix per noise level (CSV and PNG) and pictures of failing windows
// (OUT/failures/noise_<s>/, file names give truth and labeler sequences). Deterministic for any jobs and threads.
LabelerCheckReport run_labeler_check_study(const LabelerCheckStudy& study, const CheckProgress& progress = {});

}  // namespace actseq::studies
