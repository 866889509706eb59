// Degraded oracles for the closed-loop benchmark (issue #21, "Arms"): the oracle's lane-change truth made late,
// incomplete or noisy, so that a sweep shows how the planner's metric falls as the predictor gets worse and where a
// real predictor sits on that curve.
#pragma once

#include <cstdint>

#include "actseq/replay/ego_controller.hpp"

namespace actseq::replay {

struct OracleDegradation {
  // The oracle learns of every lane change this much later, seconds, [0, 3]: its 3 s of lead shrink to 3 - delay.
  double delay_s = 0;
  // This share of the lane changes is never known, [0, 1] (drawn per lane change).
  double miss_share = 0;
  // False alarms per true lane change, [0, 5]: each a lane change that did not happen, of a vehicle of the timeline
  // (one that changed lanes at least once), toward a random side, 3 s long, at a time drawn over the timeline's span.
  double false_alarms_per_change = 0;
  std::uint64_t seed = 1;

  void validate() const;  // ConfigError naming the parameter and its range
  bool degrades() const { return delay_s > 0 || miss_share > 0 || false_alarms_per_change > 0; }
};

// The degraded timeline; deterministic for a seed and a timeline. The identity without degradation.
LaneChangeTimeline degrade_timeline(const LaneChangeTimeline& truth, const OracleDegradation& degradation);

}  // namespace actseq::replay
