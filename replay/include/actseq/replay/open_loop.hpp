// The open-loop companions of a replay (issue #21): from its online predictions and the SUMO truth, per maneuver
// class how early an alarm comes against how many false alarms per vehicle-hour it costs (swept over the threshold),
// how often the most likely action flickers, and what a causal hysteresis filter saves in flicker and costs in lead.
//
// Definitions (p_a of a prediction: its largest probability of class a over the 3 s horizon, as the anticipation and
// the ego's cut-in decision read it):
// - A vehicle's predictions form runs: consecutive predictions at most 1.5 prediction periods apart. Each prediction
//   stands for one period of following the vehicle: vehicle-seconds = scored predictions x period.
// - Alarm of class a at threshold T: p_a >= T. Hysteresis (on, off): the alarm turns on at p_a >= on and stays on
//   while p_a >= off; each run starts with it off. Causal: it reads the vehicle's predictions up to then only.
// - An event is the start of a run of class a in the vehicle's truth with a prediction made in the 3 s before it;
//   its lead time is start - the earliest prediction in those 3 s with the alarm on; none: missed.
// - An alarm episode is a maximal run of consecutive predictions with the alarm on; it is false when none of its
//   predictions has class a at any step of its 3 s truth horizon.
// - Toggles: alarm changes on <-> off between consecutive predictions of a run, per vehicle-second.
// - Flicker: changes of the most likely action (the first maneuver of the top-1 ordered sequence, cruise when it
//   has none: what predictions.csv's SEQUENCE and the video show) between consecutive predictions of a run, per
//   vehicle-second.
// Only predictions of vehicles with truth (labelable in SUMO) are scored.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/replay/ego_interface.hpp"
#include "actseq/sim/ground_truth.hpp"

namespace actseq::replay {

struct HysteresisThresholds {
  double on = 0.6;
  double off = 0.4;
  void validate() const;  // ConfigError naming --hysteresis unless 0 < off <= on <= 1
};

struct OpenLoopParams {
  std::vector<double> thresholds = default_thresholds();  // the sweep, each in (0, 1]
  HysteresisThresholds hysteresis;
  double period_s = 0.5;                            // the replay's prediction period (--every)
  void validate() const;                            // ConfigError
  static std::vector<double> default_thresholds();  // 0.05, 0.10, ..., 0.95
};

// Per vehicle, its truth action at each 0.1 s step it has one, keyed by step number round(t / 0.1).
using TruthActions = std::unordered_map<std::string, std::map<long long, data::Action>>;
// The SUMO truth's labelable vehicles.
TruthActions truth_actions(const sim::GroundTruth& truth);

// One class under one alarm rule (a threshold, or the hysteresis filter).
struct AlarmScore {
  double on = 0;              // the threshold (the filter's on)
  std::optional<double> off;  // the filter's off; none for a plain threshold
  std::size_t events = 0;     // observed true starts of the class
  std::size_t detected = 0;   // of them, alarmed before the start
  std::optional<double> median_lead_s;
  std::optional<double> mean_lead_s;
  std::size_t alarms = 0;        // alarm episodes
  std::size_t false_alarms = 0;  // of them, with no class-a step in any horizon
  double false_alarms_per_vehicle_hour = 0;
  double toggles_per_vehicle_s = 0;
  std::size_t missed() const { return events - detected; }
};

struct ClassOpenLoop {
  data::Action action = data::Action::change_left;
  std::vector<AlarmScore> sweep;  // in OpenLoopParams::thresholds order
  AlarmScore at_on;               // plain threshold at the filter's on
  AlarmScore at_off;              // plain threshold at the filter's off
  AlarmScore hysteresis;
};

struct OpenLoopScores {
  std::size_t predictions = 0;  // scored (vehicles with truth)
  std::size_t runs = 0;
  double vehicle_s = 0;
  double period_s = 0;
  HysteresisThresholds hysteresis;
  std::size_t most_likely_changes = 0;
  double flicker_per_vehicle_s = 0;
  std::vector<ClassOpenLoop> classes;  // tl, tr, ll, lr
};

// `predictions` in round order (ReplayRecord::predictions).
OpenLoopScores score_open_loop(std::span<const OnlinePrediction> predictions, const TruthActions& truth,
                               const OpenLoopParams& params);

}  // namespace actseq::replay
