// Ground-truth recorder: SUMO states -> vehicle centres, math headings and true actions.
#include "actseq/sim/ground_truth.hpp"

#include <algorithm>
#include <cmath>

namespace actseq::sim {

std::string_view to_string(NotLabelableReason reason) {
  switch (reason) {
    case NotLabelableReason::uturn:
      return "uturn";
    case NotLabelableReason::teleport:
      return "teleport";
    case NotLabelableReason::unknown_lane:
      return "unknown_lane";
  }
  return "?";
}

std::vector<data::Action> VehicleTruth::actions() const {
  std::vector<data::Action> out;
  out.reserve(samples.size());
  for (const TruthSample& s : samples) out.push_back(s.action.value_or(data::Action::cruise));
  return out;
}

std::optional<std::size_t> GroundTruth::find(std::string_view vehicle_id) const {
  for (std::size_t i = 0; i < vehicles.size(); ++i)
    if (vehicles[i].id == vehicle_id) return i;
  return std::nullopt;
}

std::size_t GroundTruth::sample_count() const {
  std::size_t n = 0;
  for (const VehicleTruth& v : vehicles) n += v.samples.size();
  return n;
}

std::array<std::size_t, not_labelable_reason_count> GroundTruth::not_labelable_counts() const {
  std::array<std::size_t, not_labelable_reason_count> counts{};
  for (const VehicleTruth& v : vehicles)
    if (v.not_labelable) ++counts[static_cast<std::size_t>(*v.not_labelable)];
  return counts;
}

std::array<std::size_t, data::action_count> GroundTruth::action_step_counts() const {
  std::array<std::size_t, data::action_count> counts{};
  for (const VehicleTruth& v : vehicles) {
    if (!v.labelable()) continue;
    for (const TruthSample& s : v.samples)
      if (s.action) ++counts[static_cast<std::size_t>(*s.action)];
  }
  return counts;
}

data::Scene GroundTruth::as_scene(const std::string& city) const {
  data::Scene scene;
  scene.city = city;
  scene.tracks.reserve(vehicles.size());
  for (const VehicleTruth& v : vehicles) {
    data::Track track;
    track.id = v.id;
    track.type = data::ObjectType::others;
    track.samples.reserve(v.samples.size());
    for (const TruthSample& s : v.samples) track.samples.push_back({s.t_s, s.centre_m.x(), s.centre_m.y()});
    scene.tracks.push_back(std::move(track));
  }
  return scene;
}

std::optional<data::Action> true_action(double lateral_speed_mps, map::TurnDirection lane_turn) {
  if (lane_turn == map::TurnDirection::uturn) return std::nullopt;
  if (lateral_speed_mps > lane_change_speed_threshold_mps) return data::Action::change_left;
  if (lateral_speed_mps < -lane_change_speed_threshold_mps) return data::Action::change_right;
  if (lane_turn == map::TurnDirection::left) return data::Action::turn_left;
  if (lane_turn == map::TurnDirection::right) return data::Action::turn_right;
  return data::Action::cruise;
}

GroundTruthRecorder::GroundTruthRecorder(const map::LaneGraph& graph, double step_length_s, std::size_t expected_steps)
    : expected_steps_(expected_steps) {
  lanes_.reserve(graph.size());
  for (const map::Lane& lane : graph.lanes()) lanes_.emplace(lane.external_id, LaneSlot{lane.turn, true, std::nullopt});
  truth_.step_length_s = step_length_s;
}

GroundTruthRecorder::LaneSlot& GroundTruthRecorder::lane_slot(const std::string& lane_id) {
  LaneSlot& slot = lanes_[lane_id];  // a lane the map lacks gets a slot with in_map = false
  if (!slot.index) {
    slot.index = static_cast<std::uint32_t>(truth_.lane_ids.size());
    truth_.lane_ids.push_back(lane_id);
  }
  return slot;
}

std::size_t GroundTruthRecorder::vehicle_index(const Simulator& simulator, const std::string& id, std::size_t& cursor) {
  // SUMO lists vehicles in the same order step after step: try where the previous step had them first
  // (allowing for one vehicle that left), and only then the hash table.
  for (std::size_t probe = cursor; probe < previous_ids_.size() && probe <= cursor + 1; ++probe) {
    if (previous_ids_[probe].first == id) {
      cursor = probe + 1;
      return previous_ids_[probe].second;
    }
  }
  const auto [it, inserted] = vehicle_index_.try_emplace(id, truth_.vehicles.size());
  if (inserted) {
    VehicleTruth v;
    v.id = id;
    v.info = simulator.vehicle_info(id);
    // Room for the rest of the run (capped): no regrowth copies, and pages never written are never touched.
    const std::size_t remaining = expected_steps_ > truth_.steps ? expected_steps_ - truth_.steps + 1 : 0;
    v.samples.reserve(std::min(remaining, max_reserved_samples));
    truth_.vehicles.push_back(std::move(v));
    last_lane_.emplace_back();
    trails_.emplace_back();
  }
  return it->second;
}

void GroundTruthRecorder::observe(const Simulator& simulator) {
  ++truth_.steps;
  for (const std::string& id : simulator.teleported_ids()) {
    ++teleports_;
    // A teleport is a jump through the network: nothing a detector would track, so the vehicle is not labelable.
    const auto it = vehicle_index_.find(id);
    if (it == vehicle_index_.end()) continue;  // teleported before we ever saw it on the road
    VehicleTruth& v = truth_.vehicles[it->second];
    if (!v.not_labelable) v.not_labelable = NotLabelableReason::teleport;
  }

  const double t_s = simulator.time_s();
  std::vector<std::string> ids = simulator.vehicle_ids();
  current_ids_.clear();
  std::size_t cursor = 0;
  for (std::string& id : ids) {
    const std::size_t index = vehicle_index(simulator, id, cursor);
    VehicleTruth& v = truth_.vehicles[index];
    const VehicleState state = simulator.vehicle_state(id);

    TruthSample sample;
    sample.t_s = t_s;
    sample.heading_rad = heading_from_sumo_angle(state.angle_deg);
    sample.centre_m = vehicle_centre(state.front_m, sample.heading_rad, v.info.length_m);
    sample.speed_mps = state.speed_mps;
    sample.lateral_speed_mps = state.lateral_speed_mps;

    // Most steps a vehicle stays on the lane of its previous step: skip the lane table then.
    LastLane& last = last_lane_[index];
    if (last.slot == nullptr || last.lane_id != state.lane_id) {
      last.slot = &lane_slot(state.lane_id);  // unordered_map nodes never move: the pointer stays valid
      last.lane_id = state.lane_id;
    }
    const LaneSlot& lane = *last.slot;
    const FrontTruth& centre =
        centre_truth(trails_[index], {0.0, *lane.index, lane.turn, lane.in_map}, state.front_m, v.info.length_m);
    sample.lane = centre.lane;
    if (!centre.in_map) {
      if (!v.not_labelable) v.not_labelable = NotLabelableReason::unknown_lane;
    } else {
      // The lateral speed of this very step: SUMO moves the whole body sideways while the front does (see the class).
      sample.action = true_action(state.lateral_speed_mps, centre.turn);
      if (centre.turn == map::TurnDirection::uturn && !v.not_labelable) v.not_labelable = NotLabelableReason::uturn;
    }
    v.samples.push_back(sample);
    current_ids_.emplace_back(std::move(id), index);
  }
  previous_ids_.swap(current_ids_);
}

const GroundTruthRecorder::FrontTruth& GroundTruthRecorder::centre_truth(FrontTrail& trail, const FrontTruth& front,
                                                                         const geometry::Point& front_m,
                                                                         double length_m) {
  std::vector<FrontTruth>& steps = trail.steps;
  const bool continues = !steps.empty() && trail.last_step + 1 == truth_.steps;
  if (!continues) steps.clear();  // inserted now, or back from a teleport: the path before the jump is not the centre's
  FrontTruth now = front;
  now.odometer_m = continues ? steps.back().odometer_m + (front_m - trail.last_front_m).norm() : 0.0;
  trail.last_front_m = front_m;
  trail.last_step = truth_.steps;
  // No travel since the previous step: the latest of equal odometers is the one ever picked, so replace it (but keep
  // the first recorded step, the answer until the vehicle has moved half its length).
  if (steps.size() >= 2 && steps.back().odometer_m == now.odometer_m)
    steps.back() = now;
  else
    steps.push_back(now);
  // The centre is at the front's odometer minus half the length: drop the steps it has passed but the latest.
  const double centre_odometer_m = now.odometer_m - 0.5 * length_m;
  std::size_t passed = 0;
  while (passed + 1 < steps.size() && steps[passed + 1].odometer_m <= centre_odometer_m) ++passed;
  steps.erase(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(passed));
  return steps.front();
}

GroundTruth GroundTruthRecorder::finish() && { return std::move(truth_); }

}  // namespace actseq::sim
