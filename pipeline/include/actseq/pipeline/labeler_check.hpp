// The labeler measured against SUMO ground truth: whole tracks and Argoverse-like 5 s windows, per noise level.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "actseq/data/window.hpp"
#include "actseq/eval/metrics.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/sim/run_batch.hpp"
#include "actseq/sim/run_folder.hpp"
#include "actseq/sim/noise.hpp"

namespace actseq::pipeline {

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

// Step counts: `confusion` over steps both truth and labeler label; `rejected` counts truth-labelable steps the
// labeler refused (per truth action). Rejected steps are errors: they lower accuracy and recall.
struct StepScores {
  eval::ConfusionMatrix confusion;
  std::array<std::uint64_t, data::action_count> rejected{};

  void merge(const StepScores& other);
  std::uint64_t truth_steps() const;
  double accuracy() const;
  std::optional<double> precision(data::Action a) const;
  std::optional<double> recall(data::Action a) const;
  std::optional<double> f1(data::Action a) const;
};

// Counts of a unit (a window or a whole track) by outcome.
struct UnitCounts {
  std::uint64_t candidates = 0;         // windows cut (tracks: vehicles)
  std::uint64_t skipped = 0;            // windows with a gap > max_gap or not covered (not measured)
  std::uint64_t truth_unlabelable = 0;  // truth has no labels (u-turn, teleport): not measured
  std::uint64_t truth_labelable = 0;
  std::uint64_t rejected = 0;       // truth-labelable, labeler said not labelable
  std::uint64_t ordered_exact = 0;  // truth-labelable and labeler's ordered sequence == truth's
  std::map<std::string, std::uint64_t> rejected_reasons;
  std::map<std::string, std::uint64_t> skipped_reasons;

  void merge(const UnitCounts& other);
};

// Where the window errors come from: lane changes cut by the window's first or last step (the labeler sees only
// part of the move, which near the end can be a few centimetres) against complete ones.
struct WindowErrorAnatomy {
  std::uint64_t lane_change_steps = 0;               // truth ll/lr steps in measured windows
  std::uint64_t missed_in_changes_cut_at_start = 0;  // of those, labelled otherwise, in a change under way at step 0
  std::uint64_t missed_in_changes_cut_at_end = 0;    // ... in a change still under way at the last step
  std::uint64_t missed_in_complete_changes = 0;
  std::uint64_t extra_lane_change_steps = 0;  // labelled ll/lr where truth is not that change
  std::uint64_t ordered_failures = 0;         // labelable windows whose ordered sequence differs from truth's
  std::uint64_t ordered_failures_with_cut_maneuver = 0;  // ... where a truth maneuver touches a window edge

  void merge(const WindowErrorAnatomy& other);
};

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
  StepScores window_steps;
  StepScores track_steps;
  UnitCounts windows;
  UnitCounts tracks;
  eval::BoundaryErrors lane_change_boundaries_s;  // windows, ll and lr pooled, seconds (labeler - truth)
  WindowErrorAnatomy anatomy;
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

}  // namespace actseq::pipeline
