// Degraded oracles for the closed-loop benchmark (issue #21, "Arms"): the oracle's lane-change truth made late,
// incomplete or noisy, so that a sweep shows how the planner's metric falls as the predictor gets worse and where a
// real predictor sits on that curve.
#pragma once

#include <cstdint>
#include <string>

#include "actseq/replay/ego_controller.hpp"

namespace actseq::replay {

struct OracleDegradation {
  // The oracle learns of every lane change this much later, seconds, [0, 3]: its 3 s of lead shrink to 3 - delay.
  double delay_s = 0;
  // This share of the lane changes is never known, [0, 1] (drawn per lane change).
  double miss_share = 0;
  // False alarms per true lane change, [0, 5]: made-up 3 s lane changes toward a random side, as often per vehicle
  // and second as the timeline's changers change lanes, times this (see FalseAlarms).
  double false_alarms_per_change = 0;
  std::uint64_t seed = 1;

  void validate() const;  // ConfigError naming the parameter and its range
  bool degrades() const { return delay_s > 0 || miss_share > 0 || false_alarms_per_change > 0; }
};

// The delayed and incomplete timeline (delay_s, miss_share; false alarms are FalseAlarms'); deterministic for a seed
// and a timeline. The identity without them.
LaneChangeTimeline degrade_timeline(const LaneChangeTimeline& truth, const OracleDegradation& degradation);

// The degraded oracle's false alarms, drawn where the ego's decision looks (drawn once over the whole timeline, as in
// session 10, they fell mostly on vehicles far from the ego, which it never asks about). Time is cut into 3 s slots;
// in each slot any vehicle is falsely announced as changing lanes (toward a side drawn with it) with probability
//   q = min(1, false_alarms_per_change * changes / (changers * slots of the timeline's span)),
// i.e. as often as the timeline's changers truly change lanes, times the rate. The draw is a hash of the seed, the
// vehicle id and the slot: the same answer whenever and how often it is asked, independent of the other vehicles.
class FalseAlarms {
 public:
  FalseAlarms() = default;  // none
  FalseAlarms(const LaneChangeTimeline& truth, const OracleDegradation& degradation);

  // The false alarms of the vehicle in the slots that overlap [now_s, now_s + horizon_s].
  LaneChangeOutlook outlook(const std::string& vehicle_id, double now_s, double horizon_s) const;
  double slot_probability() const { return slot_probability_; }

  static constexpr double slot_s = 3.0;

 private:
  double slot_probability_ = 0;
  std::uint64_t seed_ = 1;
};

}  // namespace actseq::replay
