// Per-step labels scored against a truth: step scores that count refused steps as errors, outcome counts of whole
// units (windows, tracks), where the window errors come from, and the truth of recorded samples by timestamp.
// Used for the labeler against SUMO truth and for predictions against either truth (automatic labels, SUMO).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/track.hpp"
#include "actseq/eval/metrics.hpp"

namespace actseq::eval {

// Step counts: `confusion` over steps both truth and labeler label (rows truth); `rejected` counts truth steps the
// labeler refused (per truth action). Rejected steps are errors: they lower accuracy and recall, not precision.
struct StepScores {
  ConfusionMatrix confusion;
  std::array<std::uint64_t, action_count> rejected{};

  // One unit's steps: predicted[i] is the label of truth[i], nullopt where the labeler gave none (rejected).
  // ConfigError when the two differ in length.
  void add(std::span<const Action> truth, std::span<const std::optional<Action>> predicted);
  // A unit the labeler refused as a whole: every truth step is rejected.
  void add_rejected(std::span<const Action> truth);
  void merge(const StepScores& other);

  std::uint64_t truth_steps() const;                // labelled plus rejected
  double accuracy() const;                          // correct / truth steps; 0 when empty
  std::optional<double> precision(Action a) const;  // nullopt when nothing was labelled a
  std::optional<double> recall(Action a) const;     // rejected steps of truth a count as misses
  std::optional<double> f1(Action a) const;         // nullopt when precision and recall are both undefined
};

// Counts of a unit (a window or a whole track) by outcome. Reasons are keyed by their category name.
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
  double ordered_exact_fraction() const;  // of truth-labelable units; 0 when there are none
  double rejected_fraction() const;       // of truth-labelable units; 0 when there are none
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

  // One labelled window: a truth run of one action is cut when it holds the first or the last step.
  // ConfigError when truth and predicted differ in length.
  void add(std::span<const Action> truth, std::span<const Action> predicted, bool ordered_exact);
  void merge(const WindowErrorAnatomy& other);
};

// One vehicle's truth actions by timestamp (to the millisecond): recorded samples carry the simulator's timestamps,
// a subset of the truth's after dropped samples, and look up their truth here.
class TruthTimeline {
 public:
  // One action per truth sample (ConfigError otherwise); on repeated timestamps the first one counts.
  TruthTimeline(std::string vehicle_id, std::span<const data::TrackSample> samples, std::span<const Action> actions);

  // Truth action of each sample; Error naming the vehicle and the time when one has no truth.
  std::vector<Action> actions_at(std::span<const data::TrackSample> samples) const;

 private:
  std::string vehicle_id_;
  std::unordered_map<long long, Action> action_by_ms_;
};

}  // namespace actseq::eval
