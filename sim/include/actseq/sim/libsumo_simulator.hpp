// The one adapter around libsumo (SUMO linked in-process). libsumo is a process-wide singleton: at most one
// LibsumoSimulator exists per process at a time; parallel simulations run in separate processes.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "actseq/sim/simulator.hpp"

namespace actseq::sim {

// Where a scripted vehicle starts (tests and demos; scenario traffic comes from route files).
struct ScriptedVehicle {
  std::string id;
  std::vector<std::string> route_edges;
  std::string type_id = "DEFAULT_VEHTYPE";
  double depart_s = 0;  // must not be in the past
  int depart_lane = 0;  // lane index, 0 = rightmost
  double depart_speed_mps = 10.0;
  double depart_pos_m = 0.0;  // from the start of the first edge
};

class LibsumoSimulator final : public Simulator {
 public:
  // Throws ConfigError if another LibsumoSimulator is alive in this process.
  LibsumoSimulator();
  LibsumoSimulator(const LibsumoSimulator&) = delete;
  LibsumoSimulator& operator=(const LibsumoSimulator&) = delete;
  ~LibsumoSimulator() override;  // closes SUMO if still running

  // Validates the config, sets SUMO_HOME if unset, starts SUMO. Every SUMO failure becomes an ExternalError whose
  // message carries SUMO's own error line (read back from config.error_log); bad files are caught before SUMO.
  void start(const SimulatorConfig& config) override;
  void step() override;
  void close() override;
  bool running() const { return running_; }

  double time_s() const override;
  std::vector<std::string> vehicle_ids() const override;
  VehicleInfo vehicle_info(const std::string& id) const override;
  VehicleState vehicle_state(const std::string& id) const override;
  VehicleRoad vehicle_road(const std::string& id) const override;
  std::optional<Leader> leader(const std::string& id, double max_distance_m) const override;
  std::vector<std::string> teleported_ids() const override;
  std::vector<std::string> arrived_ids() const override;
  std::vector<std::string> colliding_ids() const override;
  std::size_t expected_vehicle_count() const override;
  std::string engine_version() const override;
  // TrafficLight::getRedYellowGreenState per traffic light, letter i on the junction lane (viaLane) of each of its
  // controlled links i; the links are read once per start (a program switch keeps them).
  std::vector<LaneSignalLetter> signal_letters() const override;
  void change_speed(const std::string& id, double speed_mps, double duration_s) override;
  void release_speed(const std::string& id) override;

  // Scripted control, for tests that need a vehicle to do an exact maneuver.
  void add_vehicle(const ScriptedVehicle& vehicle);
  // SUMO laneChangeMode bit set (0 = no lane changes of its own; 512 = only TraCI requests, collision-free).
  void set_lane_change_mode(const std::string& id, int mode);
  // Ask the vehicle to move to `lane_index` and stay there for `hold_s` seconds (TraCI changeLane).
  void change_lane(const std::string& id, int lane_index, double hold_s);

 private:
  void require_running(const char* what) const;
  void require_on_road(const std::string& id) const;  // MissingIdError, instead of SUMO's own message

  bool running_ = false;
  SimulatorConfig config_;
  // Per traffic light (SUMO's id order), per link index, the junction lanes of its links; read on first use.
  struct SignalLinks {
    std::string tls_id;
    std::vector<std::vector<std::string>> junction_lanes;
  };
  mutable std::optional<std::vector<SignalLinks>> signal_links_;
};

}  // namespace actseq::sim
