// A scripted Simulator for tests and benchmarks: vehicles replay given per-step states, no SUMO involved.
// Speed control acts on the reported speed only (positions stay scripted): after change_speed at step k0 with
// n = max(1, round(duration / step length)) steps, step k0 + j (1 <= j <= n) reports v0 + (target - v0) * j / n, where
// v0 is the speed reported at k0; from step k0 + n + 1 on, or after release_speed, the scripted speed again (as SUMO's
// driver takes over after slowDown).
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "actseq/sim/simulator.hpp"

namespace actseq::sim {

struct FakeVehicle {
  std::string id;
  VehicleInfo info;
  std::size_t first_step = 1;            // on the road after this many step() calls (states[0] is shown then)
  std::vector<VehicleState> states;      // one per step while on the road
  VehicleRoad road;                      // what vehicle_road reports (constant)
  std::set<std::size_t> missing_steps;   // offsets into `states` at which the vehicle is off the road (teleporting)
  std::set<std::size_t> teleport_steps;  // offsets at which it starts a teleport (reported by teleported_ids)
};

// A scripted traffic-light change: after `from_step` step() calls and until the lane's next change, the link through
// junction lane `lane_id` shows SUMO's letter `letter` (before a lane's first change it is not reported).
struct FakeSignalChange {
  std::size_t from_step = 1;
  std::string lane_id;
  char letter = 'r';
};

class FakeSimulator final : public Simulator {
 public:
  explicit FakeSimulator(std::vector<FakeVehicle> vehicles, std::vector<FakeSignalChange> signals = {});

  void start(const SimulatorConfig& config) override;  // only takes the step length; files are not read
  void step() override;
  void close() override { running_ = false; }

  double time_s() const override;
  std::vector<std::string> vehicle_ids() const override;
  VehicleInfo vehicle_info(const std::string& id) const override;
  VehicleState vehicle_state(const std::string& id) const override;
  VehicleRoad vehicle_road(const std::string& id) const override;
  // Nearest vehicle ahead on the same lane id (along the follower's heading), gap = distance - its length.
  std::optional<Leader> leader(const std::string& id, double max_distance_m) const override;
  std::vector<std::string> teleported_ids() const override;
  std::vector<std::string> arrived_ids() const override;
  std::size_t expected_vehicle_count() const override;
  std::string engine_version() const override { return "fake"; }
  // Each scripted lane's current letter, in order of the lanes' first change.
  std::vector<LaneSignalLetter> signal_letters() const override;
  void change_speed(const std::string& id, double speed_mps, double duration_s) override;
  void release_speed(const std::string& id) override;

 private:
  const FakeVehicle& vehicle(const std::string& id) const;  // throws MissingIdError
  // Offset into the vehicle's states at the current step, if its script covers it.
  std::optional<std::size_t> offset(const FakeVehicle& v) const;

  struct SpeedChange {
    std::size_t from_step = 0;  // steps_done_ when it was asked for
    std::size_t steps = 0;      // length of the ramp
    double from_mps = 0;
    double to_mps = 0;
  };

  std::vector<FakeVehicle> vehicles_;
  std::vector<FakeSignalChange> signals_;
  std::map<std::string, SpeedChange, std::less<>> speed_changes_;
  std::map<std::string, std::size_t, std::less<>> by_id_;
  std::size_t steps_done_ = 0;
  double step_length_s_ = 0.1;
  bool running_ = false;
};

}  // namespace actseq::sim
