// The traffic simulator as the recorder and the replay ego see it: start, step, per-vehicle queries (SUMO
// conventions) and the speed control a replayed vehicle needs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "actseq/map/geometry.hpp"

namespace actseq::sim {

// What a simulation run needs. SUMO is started with exactly these settings (see LibsumoSimulator::start).
struct SimulatorConfig {
  std::filesystem::path net_file;
  std::vector<std::filesystem::path> route_files;       // flows / trips / routes (.rou.xml)
  std::vector<std::filesystem::path> additional_files;  // vehicle types (.add.xml)
  double step_length_s = 0.1;
  double end_s = 60.0;
  std::uint64_t seed = 1;
  // > 0: lane changes take this long and move the car smoothly (the lane id flips at the midpoint).
  double lane_change_duration_s = 3.0;
  // Every SUMO warning and error goes here; errors that stop SUMO are read back from it for the message.
  std::filesystem::path error_log;
  bool show_sumo_warnings = false;         // SUMO prints warnings (teleports...) on stderr; off keeps progress readable
  std::vector<std::string> extra_options;  // more SUMO options, e.g. {"--time-to-teleport", "120"}

  // Throws ConfigError (bad numbers, refused extra options) or InputError (missing file).
  void validate() const;
};

// Throws ConfigError for extra SUMO options that would break the truth (--lateral-resolution), hang or skip the
// simulation (--remote-port, --help...) or that actseq sets itself (--step-length, --seed...).
void check_extra_sumo_options(const std::vector<std::string>& options);

// Constant for a vehicle's lifetime: queried once, when it first appears.
struct VehicleInfo {
  std::string type_id;  // SUMO vType id ("car", "truck"...)
  std::string vclass;   // SUMO vehicle class ("passenger", "truck", "bus"...)
  double length_m = 5.0;
};

// One vehicle at the current step, in SUMO's conventions (convert with vehicle_centre / heading_from_sumo_angle).
struct VehicleState {
  geometry::Point front_m = geometry::Point::Zero();  // SUMO position: the centre of the FRONT bumper
  double angle_deg = 0;                               // SUMO angle: 0 = north (+y), clockwise, degrees
  double speed_mps = 0;
  double lateral_speed_mps = 0;  // > 0 while moving to the left lane, < 0 to the right, 0 otherwise
  std::string lane_id;           // ":junction_link_lane" while inside a junction
};

// Where on the network a vehicle is, beyond its lane id (not needed for the truth, so not queried every step).
struct VehicleRoad {
  std::string road_id;  // edge id
  int lane_index = 0;   // 0 = rightmost lane of the edge
};

// The vehicle a driver follows: the next one ahead on its lane and the lanes its route continues on.
struct Leader {
  std::string id;
  double gap_m = 0;  // the follower's front bumper to the leader's rear bumper
};

// A signalled link's junction (internal) lane and the signal letter its link shows now (SUMO's, data/signals.hpp
// says which lane carries a signal and why).
struct LaneSignalLetter {
  std::string lane_id;
  char letter = 'r';
  bool operator==(const LaneSignalLetter&) const = default;
};

// The simulator interface: LibsumoSimulator in production, FakeSimulator in tests.
class Simulator {
 public:
  virtual ~Simulator() = default;

  virtual void start(const SimulatorConfig& config) = 0;
  virtual void step() = 0;  // one step of config.step_length_s
  virtual void close() = 0;

  virtual double time_s() const = 0;
  // Vehicles on the road now (a vehicle being teleported is not on the road).
  virtual std::vector<std::string> vehicle_ids() const = 0;
  virtual VehicleInfo vehicle_info(const std::string& id) const = 0;
  // Everything the recorder needs each step, in one call.
  virtual VehicleState vehicle_state(const std::string& id) const = 0;
  virtual VehicleRoad vehicle_road(const std::string& id) const = 0;
  // The leader within `max_distance_m` of the front bumper (SUMO's Vehicle::getLeader), nullopt when none.
  virtual std::optional<Leader> leader(const std::string& id, double max_distance_m) const = 0;
  // Vehicles that started a teleport / arrived during the last step.
  virtual std::vector<std::string> teleported_ids() const = 0;
  virtual std::vector<std::string> arrived_ids() const = 0;
  // Vehicles in a collision during the last step (SUMO's collision check, --collision.*); none unless overridden.
  virtual std::vector<std::string> colliding_ids() const { return {}; }
  // Vehicles on the road plus those still waiting to be inserted: 0 means nothing more will happen.
  virtual std::size_t expected_vehicle_count() const = 0;
  // Name and version of the engine ("SUMO 1.15.0", "fake").
  virtual std::string engine_version() const = 0;
  // Every traffic light's links at the current step: one entry per link that has a junction lane (links without one
  // carry no state). A simulator without traffic lights returns none (the default).
  virtual std::vector<LaneSignalLetter> signal_letters() const { return {}; }

  // Control of one vehicle (the replay ego). Moves its speed linearly from the current one to `speed_mps` over the
  // next `duration_s` (SUMO's Vehicle::slowDown; it may speed up too), within its acceleration limits; afterwards
  // the simulator's own driver model takes over again. ConfigError for a negative or non-finite speed or duration;
  // MissingIdError for a vehicle not on the road.
  virtual void change_speed(const std::string& id, double speed_mps, double duration_s) = 0;
  // Gives the vehicle's speed back to the simulator's own driver model at once (SUMO's Vehicle::setSpeed(id, -1)).
  virtual void release_speed(const std::string& id) = 0;
};

// Throws ConfigError unless speed_mps and duration_s are finite and >= 0 (the arguments of change_speed).
void check_speed_change(double speed_mps, double duration_s);

// Vehicle centre from SUMO's front bumper position: back by half the length along the heading.
geometry::Point vehicle_centre(const geometry::Point& front_m, double heading_rad, double length_m);
// SUMO angle (0 = north, clockwise, degrees) -> math heading (0 = +x, counter-clockwise, radians, (-pi, pi]).
double heading_from_sumo_angle(double angle_deg);

}  // namespace actseq::sim
