// Simulator ground truth: per vehicle per step, the noise-free centre pose, lane and true action (DESIGN.md rules).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/track.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/sim/simulator.hpp"

namespace actseq::sim {

// Why a vehicle gets no labels. The first reason met is kept.
enum class NotLabelableReason { uturn, teleport, unknown_lane };
inline constexpr std::size_t not_labelable_reason_count = 3;
std::string_view to_string(NotLabelableReason reason);  // "uturn", "teleport", "unknown_lane"

// Pose (centre_m, heading_rad, speeds) is the vehicle's at t_s. Lane and turn are timed at the centre too (see
// GroundTruthRecorder): the front's at the last step when the front was where the centre is now.
struct TruthSample {
  double t_s = 0;
  geometry::Point centre_m = geometry::Point::Zero();  // vehicle centre (not SUMO's front bumper)
  double heading_rad = 0;                              // math convention: 0 = +x, counter-clockwise
  double speed_mps = 0;
  double lateral_speed_mps = 0;  // SUMO's, + = left
  std::uint32_t lane = 0;        // index into GroundTruth::lane_ids (compact: a run records millions of samples)
  // The true action at this step; empty where the step itself has none (on a u-turn lane, on an unknown lane).
  std::optional<data::Action> action;
};

struct VehicleTruth {
  std::string id;
  VehicleInfo info;
  std::vector<TruthSample> samples;  // one per step on the road, increasing t_s (a teleport leaves a gap)
  std::optional<NotLabelableReason> not_labelable;

  bool labelable() const { return !not_labelable.has_value(); }
  // Per-step actions (only meaningful when labelable()).
  std::vector<data::Action> actions() const;
};

struct GroundTruth {
  double step_length_s = 0.1;
  std::size_t steps = 0;               // simulation steps observed
  std::vector<VehicleTruth> vehicles;  // in order of first appearance
  std::vector<std::string> lane_ids;   // SUMO lane ids, in order of first sight (by a vehicle's front)

  const std::string& lane_id(const TruthSample& sample) const { return lane_ids.at(sample.lane); }

  std::optional<std::size_t> find(std::string_view vehicle_id) const;
  std::size_t sample_count() const;
  std::array<std::size_t, not_labelable_reason_count> not_labelable_counts() const;
  // Steps per action over labelable vehicles, in data::all_actions order.
  std::array<std::size_t, data::action_count> action_step_counts() const;
  // The noise-free tracks (vehicle centres) as a Scene; tracks in vehicle order, all of type OTHERS.
  data::Scene as_scene(const std::string& city) const;
};

// Lateral speed below this (m/s) counts as "not changing lanes": SUMO reports exactly 0 outside a maneuver.
inline constexpr double lane_change_speed_threshold_mps = 1e-6;

// The truth rule of DESIGN.md for one step: lane change while the lateral speed is not 0 (+ = left), else a turn
// while on an internal lane whose connection turns left / right, else cruise. nullopt on a u-turn lane.
std::optional<data::Action> true_action(double lateral_speed_mps, map::TurnDirection lane_turn);

// Observes a Simulator after each step and accumulates the truth of every vehicle.
//
// SUMO reports the lane at the front bumper (a truck's nose enters a turn 6 m before its centre), but the
// recordings are of the centre and a labeler cannot know a vehicle's length. So the truth is timed at the centre:
// with odometer(t) the distance the front has travelled since insertion, the lane at step t, and with it the turn
// and the u-turn / unknown-lane reasons, are the front's at the latest step t' with
// odometer(t') <= odometer(t) - length / 2 (the step when the front was where the centre is now). Until the
// vehicle has travelled half its length after insertion (or after a teleport) they are the front's first ones.
// A lane change is not delayed: SUMO turns the body as the front moves sideways, so the centre we record (front
// minus half the length along SUMO's angle) moves sideways over exactly the steps with lateral speed != 0 (a 12 m
// bus: both start and stop on the same step). A teleport makes the vehicle not labelable at once.
class GroundTruthRecorder {
 public:
  // Turn directions are copied from the graph (SUMO lane ids are the external ids): no reference is kept.
  // `expected_steps` (the run's length, 0 if unknown) only sizes each vehicle's sample buffer up front.
  GroundTruthRecorder(const map::LaneGraph& graph, double step_length_s, std::size_t expected_steps = 0);

  // Call once after every Simulator::step().
  void observe(const Simulator& simulator);
  std::size_t vehicles_seen() const { return truth_.vehicles.size(); }
  std::size_t steps_observed() const { return truth_.steps; }
  std::size_t teleports_seen() const { return teleports_; }  // teleport starts, including repeated ones
  GroundTruth finish() &&;

 private:
  // Index into truth_.vehicles, adding the vehicle when first seen; `cursor` walks the previous step's id list.
  std::size_t vehicle_index(const Simulator& simulator, const std::string& id, std::size_t& cursor);

  struct LaneSlot {
    map::TurnDirection turn = map::TurnDirection::none;
    bool in_map = false;
    std::optional<std::uint32_t> index;  // into truth_.lane_ids once a sample used the lane
  };
  LaneSlot& lane_slot(const std::string& lane_id);

  static constexpr std::size_t max_reserved_samples = 3000;  // 5 min at 10 Hz; longer tracks grow as usual

  struct LastLane {
    std::string lane_id;
    const LaneSlot* slot = nullptr;
  };

  // The front's lane at one step, waiting for the centre to get there.
  struct FrontTruth {
    double odometer_m = 0;
    std::uint32_t lane = 0;  // into truth_.lane_ids
    map::TurnDirection turn = map::TurnDirection::none;
    bool in_map = false;
  };
  // Per vehicle: the front's truth over the last half length of travel (older steps are dropped as the centre
  // passes them; steps without travel replace each other, so a queued vehicle keeps one), oldest first.
  struct FrontTrail {
    std::vector<FrontTruth> steps;  // a handful: half a length of travel
    geometry::Point last_front_m = geometry::Point::Zero();
    std::size_t last_step = 0;  // truth_.steps when last on the road: a gap (teleport) restarts the trail
  };
  // Appends the front's truth of this step and returns the centre's (see the class comment).
  const FrontTruth& centre_truth(FrontTrail& trail, const FrontTruth& front, const geometry::Point& front_m,
                                 double length_m);

  std::unordered_map<std::string, LaneSlot> lanes_;
  std::size_t expected_steps_ = 0;
  std::vector<LastLane> last_lane_;                                // per vehicle, parallel to truth_.vehicles
  std::vector<FrontTrail> trails_;                                 // per vehicle, parallel to truth_.vehicles
  std::vector<std::pair<std::string, std::size_t>> previous_ids_;  // last step's (id, vehicle index), SUMO order
  std::vector<std::pair<std::string, std::size_t>> current_ids_;
  std::unordered_map<std::string, std::size_t> vehicle_index_;
  GroundTruth truth_;
  std::size_t teleports_ = 0;
};

}  // namespace actseq::sim
