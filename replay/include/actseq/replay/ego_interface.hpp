// The ego's interface to the replay (issue #12, "Closing the loop"): what a prediction-aware ego controller
// (ego_controller.hpp, ego_run.hpp) receives every simulation step. Keep it stable.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <span>
#include <string>

#include "actseq/data/action.hpp"
#include "actseq/sim/simulator.hpp"

namespace actseq::replay {

inline constexpr std::size_t kReplayFutureSteps = 30;  // 3 s at 10 Hz: the network's horizon

// One online prediction of one vehicle, from the recording up to then only. made_at_s is its t0: the time of the
// vehicle's latest recorded sample at the prediction round (the round's time, or up to 0.3 s before it when the
// detector dropped the latest samples). probabilities[k][a]: probability of action a (data::all_actions order: c,
// tl, tr, ll, lr) at made_at_s + 0.1 s * (k + 1).
struct OnlinePrediction {
  std::string vehicle_id;
  double made_at_s = 0;
  std::array<std::array<float, data::action_count>, kReplayFutureSteps> probabilities{};

  // Largest probability of `action` over the steps whose time is at most made_at_s + horizon_s.
  float max_probability(data::Action action, double horizon_s = 3.0) const;
};

// Called after every simulation step while there is an ego (never with --ego none), before the next step: the
// simulator (the ego may be controlled through change_speed / release_speed), the ego's id, the simulation time,
// and the latest prediction of every vehicle predicted in the most recent prediction round that is still on the road,
// the ego excluded (its neighbours within the radius), sorted by vehicle id. The span is valid during the call only.
using StepHook = std::function<void(sim::Simulator& simulator, const std::string& ego_id, double time_s,
                                    std::span<const OnlinePrediction> neighbour_predictions)>;

}  // namespace actseq::replay
