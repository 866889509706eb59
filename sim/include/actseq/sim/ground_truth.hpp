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
  std::vector<std::string> lane_ids;   // SUMO lane ids, in order of first use by a sample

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

  std::unordered_map<std::string, LaneSlot> lanes_;
  std::size_t expected_steps_ = 0;
  std::vector<LastLane> last_lane_;  // per vehicle, parallel to truth_.vehicles
  std::vector<std::pair<std::string, std::size_t>> previous_ids_;  // last step's (id, vehicle index), SUMO order
  std::vector<std::pair<std::string, std::size_t>> current_ids_;
  std::unordered_map<std::string, std::size_t> vehicle_index_;
  GroundTruth truth_;
  std::size_t teleports_ = 0;
};

}  // namespace actseq::sim
