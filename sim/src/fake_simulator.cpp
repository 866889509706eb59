// FakeSimulator: replays scripted vehicle states step by step.
#include "actseq/sim/fake_simulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "actseq/core/error.hpp"

namespace actseq::sim {

FakeSimulator::FakeSimulator(std::vector<FakeVehicle> vehicles, std::vector<FakeSignalChange> signals)
    : vehicles_(std::move(vehicles)), signals_(std::move(signals)) {
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    if (!by_id_.emplace(vehicles_[i].id, i).second)
      throw ConfigError(fmt::format("FakeSimulator: vehicle id {} is scripted twice", vehicles_[i].id));
    if (vehicles_[i].first_step == 0)
      throw ConfigError(fmt::format("FakeSimulator: vehicle {} must appear after the first step", vehicles_[i].id));
  }
}

std::vector<LaneSignalLetter> FakeSimulator::signal_letters() const {
  std::vector<LaneSignalLetter> letters;
  std::vector<std::size_t> latest_step;  // parallel to letters: the step of the change it shows
  for (const FakeSignalChange& change : signals_) {
    if (change.from_step > steps_done_) continue;
    const auto lane = std::find_if(letters.begin(), letters.end(),
                                   [&](const LaneSignalLetter& l) { return l.lane_id == change.lane_id; });
    if (lane == letters.end()) {
      letters.push_back({change.lane_id, change.letter});
      latest_step.push_back(change.from_step);
      continue;
    }
    const auto k = static_cast<std::size_t>(lane - letters.begin());
    if (change.from_step >= latest_step[k]) {
      lane->letter = change.letter;
      latest_step[k] = change.from_step;
    }
  }
  return letters;
}

void FakeSimulator::start(const SimulatorConfig& config) {
  if (!(config.step_length_s > 0)) throw ConfigError("FakeSimulator: step length must be > 0");
  step_length_s_ = config.step_length_s;
  steps_done_ = 0;
  speed_changes_.clear();
  running_ = true;
}

void FakeSimulator::step() {
  if (!running_) throw ConfigError("FakeSimulator::step: not started");
  ++steps_done_;
}

double FakeSimulator::time_s() const {
  return std::round(static_cast<double>(steps_done_) * step_length_s_ * 1000.0) / 1000.0;
}

std::optional<std::size_t> FakeSimulator::offset(const FakeVehicle& v) const {
  if (steps_done_ < v.first_step) return std::nullopt;
  const std::size_t k = steps_done_ - v.first_step;
  if (k >= v.states.size()) return std::nullopt;
  return k;
}

std::vector<std::string> FakeSimulator::vehicle_ids() const {
  std::vector<std::string> ids;
  for (const FakeVehicle& v : vehicles_) {
    const auto k = offset(v);
    if (k && !v.missing_steps.contains(*k)) ids.push_back(v.id);
  }
  return ids;
}

const FakeVehicle& FakeSimulator::vehicle(const std::string& id) const {
  const auto it = by_id_.find(id);
  if (it == by_id_.end()) throw MissingIdError(fmt::format("FakeSimulator: no vehicle {}", id));
  return vehicles_[it->second];
}

VehicleInfo FakeSimulator::vehicle_info(const std::string& id) const { return vehicle(id).info; }

VehicleState FakeSimulator::vehicle_state(const std::string& id) const {
  const FakeVehicle& v = vehicle(id);
  const auto k = offset(v);
  if (!k || v.missing_steps.contains(*k))
    throw MissingIdError(fmt::format("FakeSimulator: vehicle {} is not on the road at t={}", id, time_s()));
  VehicleState state = v.states[*k];
  if (const auto change = speed_changes_.find(id); change != speed_changes_.end()) {
    const SpeedChange& c = change->second;
    const std::size_t j = steps_done_ - c.from_step;
    if (j >= 1 && j <= c.steps)
      state.speed_mps = c.from_mps + (c.to_mps - c.from_mps) * static_cast<double>(j) / static_cast<double>(c.steps);
  }
  return state;
}

void FakeSimulator::change_speed(const std::string& id, double speed_mps, double duration_s) {
  check_speed_change(speed_mps, duration_s);
  const double from_mps = vehicle_state(id).speed_mps;  // also the "on the road" check
  const auto steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(duration_s / step_length_s_)));
  speed_changes_.insert_or_assign(id, SpeedChange{steps_done_, steps, from_mps, speed_mps});
}

void FakeSimulator::release_speed(const std::string& id) {
  vehicle_state(id);  // same "on the road" check
  speed_changes_.erase(id);
}

VehicleRoad FakeSimulator::vehicle_road(const std::string& id) const {
  vehicle_state(id);  // same "on the road" check
  return vehicle(id).road;
}

std::optional<Leader> FakeSimulator::leader(const std::string& id, double max_distance_m) const {
  const VehicleState follower = vehicle_state(id);
  const double heading_rad = heading_from_sumo_angle(follower.angle_deg);
  const geometry::Point ahead(std::cos(heading_rad), std::sin(heading_rad));
  std::optional<Leader> nearest;
  for (const std::string& other : vehicle_ids()) {
    if (other == id) continue;
    const VehicleState state = vehicle_state(other);
    if (state.lane_id != follower.lane_id) continue;
    const double distance_m = (state.front_m - follower.front_m).dot(ahead);
    if (distance_m <= 0) continue;
    const double gap_m = distance_m - vehicle(other).info.length_m;
    if (gap_m > max_distance_m || (nearest && nearest->gap_m <= gap_m)) continue;
    nearest = Leader{other, gap_m};
  }
  return nearest;
}

std::vector<std::string> FakeSimulator::teleported_ids() const {
  std::vector<std::string> ids;
  for (const FakeVehicle& v : vehicles_) {
    const auto k = offset(v);
    if (k && v.teleport_steps.contains(*k)) ids.push_back(v.id);
  }
  return ids;
}

std::vector<std::string> FakeSimulator::arrived_ids() const {
  std::vector<std::string> ids;
  for (const FakeVehicle& v : vehicles_)
    if (steps_done_ == v.first_step + v.states.size()) ids.push_back(v.id);  // the step after its last state
  return ids;
}

std::size_t FakeSimulator::expected_vehicle_count() const {
  std::size_t count = 0;
  for (const FakeVehicle& v : vehicles_)
    if (steps_done_ < v.first_step + v.states.size()) ++count;
  return count;
}

}  // namespace actseq::sim
