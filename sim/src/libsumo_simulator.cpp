// LibsumoSimulator: the only file that includes libsumo. Every libsumo exception becomes an actseq ExternalError.
#include "actseq/sim/libsumo_simulator.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <libsumo/libsumo.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>

#include "actseq/core/error.hpp"
#include "external_tool.hpp"

namespace actseq::sim {

namespace {

// libsumo keeps one simulation per process: this flag makes a second adapter an error instead of a corruption.
std::atomic<bool> adapter_alive{false};

std::string join(const std::vector<std::filesystem::path>& files) {
  std::string out;
  for (const auto& file : files) {
    if (!out.empty()) out += ',';
    out += file.string();
  }
  return out;
}

// Runs a libsumo call; TraCIException / std::exception -> ExternalError "SUMO <what>: <message>".
// `console_log` is read when the error log has nothing (errors in the command line come before SUMO opens it).
template <typename F>
auto guarded(const char* what, const std::filesystem::path& error_log, F&& call,
             const std::filesystem::path& console_log = {}) -> decltype(call()) {
  try {
    return call();
  } catch (const std::exception& e) {
    // libsumo's own text is often just "Process Error"; SUMO wrote the real reason to the error log.
    std::string message = e.what();
    std::string logged = error_log.empty() ? std::string() : detail::sumo_errors(error_log);
    if (logged.empty() && !console_log.empty()) logged = detail::sumo_errors(console_log);
    if (!logged.empty() && logged.find(message) == std::string::npos) message = logged + " (" + message + ")";
    for (char& c : message)
      if (c == '\n' || c == '\r') c = ' ';
    throw ExternalError(fmt::format("SUMO {}: {}", what, message));
  }
}

// While alive, the process's stdout and stderr go to a file: SUMO prints its start-up errors, banner and hints on
// the console itself, which would break the CLI's one-line error. Restored (and flushed) on destruction.
class ConsoleCapture {
 public:
  explicit ConsoleCapture(const std::filesystem::path& file) {
    if (file.empty()) return;
    const int target = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (target < 0) return;  // nothing captured: SUMO's messages simply stay on the console
    std::fflush(stdout);
    std::fflush(stderr);
    saved_out_ = ::dup(STDOUT_FILENO);
    saved_err_ = ::dup(STDERR_FILENO);
    ::dup2(target, STDOUT_FILENO);
    ::dup2(target, STDERR_FILENO);
    ::close(target);
  }
  ConsoleCapture(const ConsoleCapture&) = delete;
  ConsoleCapture& operator=(const ConsoleCapture&) = delete;
  ~ConsoleCapture() {
    if (saved_out_ < 0) return;
    std::cout.flush();
    std::fflush(stdout);
    std::fflush(stderr);
    ::dup2(saved_out_, STDOUT_FILENO);
    ::dup2(saved_err_, STDERR_FILENO);
    ::close(saved_out_);
    ::close(saved_err_);
  }

 private:
  int saved_out_ = -1;
  int saved_err_ = -1;
};

// SUMO's console messages during start-up land next to its error log.
std::filesystem::path console_log_for(const std::filesystem::path& error_log) {
  if (error_log.empty()) return {};
  std::filesystem::path console = error_log;
  console.replace_extension(".console.log");
  return console;
}

}  // namespace

LibsumoSimulator::LibsumoSimulator() {
  if (adapter_alive.exchange(true))
    throw ConfigError(
        "libsumo is a process-wide singleton: only one LibsumoSimulator may exist per process "
        "(run parallel simulations in separate processes)");
}

LibsumoSimulator::~LibsumoSimulator() {
  if (running_) {
    try {
      libsumo::Simulation::close();
    } catch (...) {  // destructors must not throw; SUMO is shutting down anyway
    }
  }
  adapter_alive = false;
}

void LibsumoSimulator::start(const SimulatorConfig& config) {
  if (running_) throw ConfigError("LibsumoSimulator::start: SUMO is already running; close() it first");
  config.validate();
  detail::ensure_sumo_home();
  config_ = config;

  std::vector<std::string> args{"sumo", "--net-file", config.net_file.string(), "--step-length",
                                fmt::format("{}", config.step_length_s), "--begin", "0", "--end",
                                fmt::format("{}", config.end_s), "--seed",
                                fmt::format("{}", config.seed % 2147483647u),  // SUMO's seed is an int
                                "--lanechange.duration", fmt::format("{}", config.lane_change_duration_s),
                                "--no-step-log", "true", "--duration-log.disable", "true", "--xml-validation", "never",
                                // a flow between unconnected edges drops the vehicle with a warning, not the run
                                "--ignore-route-errors", "true"};
  if (!config.route_files.empty()) args.insert(args.end(), {"--route-files", join(config.route_files)});
  if (!config.additional_files.empty()) args.insert(args.end(), {"--additional-files", join(config.additional_files)});
  if (!config.error_log.empty()) {
    std::filesystem::remove(config.error_log);
    args.insert(args.end(), {"--error-log", config.error_log.string()});
  }
  if (!config.show_sumo_warnings) args.insert(args.end(), {"--no-warnings", "true"});
  args.insert(args.end(), config.extra_options.begin(), config.extra_options.end());

  {
    const std::filesystem::path console = console_log_for(config.error_log);
    if (!console.empty()) std::filesystem::remove(console);
    const ConsoleCapture capture(console);
    guarded(
        "failed to start", config.error_log, [&] { libsumo::Simulation::start(args); }, console);
  }
  running_ = true;
}

void LibsumoSimulator::require_running(const char* what) const {
  if (!running_) throw ConfigError(fmt::format("LibsumoSimulator::{}: SUMO is not running (call start first)", what));
}

void LibsumoSimulator::step() {
  require_running("step");
  try {
    guarded("failed during a step", config_.error_log, [] { libsumo::Simulation::step(); });
  } catch (...) {
    close();  // after a failed step SUMO's state is undefined; do not let anyone step on
    throw;
  }
}

void LibsumoSimulator::close() {
  if (!running_) return;
  running_ = false;
  signal_links_.reset();
  guarded("failed to close", config_.error_log, [] { libsumo::Simulation::close(); });
}

double LibsumoSimulator::time_s() const {
  require_running("time_s");
  // SUMO counts milliseconds internally: round so 0.1 s steps give 12.3, not 12.300000000000001.
  return std::round(guarded("time query", config_.error_log, [] { return libsumo::Simulation::getTime(); }) * 1000.0) /
         1000.0;
}

std::vector<LaneSignalLetter> LibsumoSimulator::signal_letters() const {
  require_running("signal_letters");
  return guarded("traffic light query", config_.error_log, [&] {
    if (!signal_links_) {
      std::vector<SignalLinks> links;
      for (const std::string& tls : libsumo::TrafficLight::getIDList()) {
        SignalLinks& entry = links.emplace_back(SignalLinks{tls, {}});
        for (const std::vector<libsumo::TraCILink>& link : libsumo::TrafficLight::getControlledLinks(tls)) {
          std::vector<std::string>& lanes = entry.junction_lanes.emplace_back();
          for (const libsumo::TraCILink& l : link)
            if (!l.viaLane.empty()) lanes.push_back(l.viaLane);
        }
      }
      signal_links_ = std::move(links);
    }
    std::vector<LaneSignalLetter> letters;
    for (const SignalLinks& tls : *signal_links_) {
      const std::string state = libsumo::TrafficLight::getRedYellowGreenState(tls.tls_id);
      for (std::size_t i = 0; i < tls.junction_lanes.size() && i < state.size(); ++i)
        for (const std::string& lane : tls.junction_lanes[i]) letters.push_back({lane, state[i]});
    }
    return letters;
  });
}

std::vector<std::string> LibsumoSimulator::vehicle_ids() const {
  require_running("vehicle_ids");
  return guarded("vehicle list", config_.error_log, [] { return libsumo::Vehicle::getIDList(); });
}

VehicleInfo LibsumoSimulator::vehicle_info(const std::string& id) const {
  require_running("vehicle_info");
  return guarded("vehicle query", config_.error_log, [&] {
    return VehicleInfo{libsumo::Vehicle::getTypeID(id), libsumo::Vehicle::getVehicleClass(id),
                       libsumo::Vehicle::getLength(id)};
  });
}

VehicleState LibsumoSimulator::vehicle_state(const std::string& id) const {
  require_running("vehicle_state");
  return guarded("vehicle query", config_.error_log, [&] {
    const libsumo::TraCIPosition front = libsumo::Vehicle::getPosition(id);
    VehicleState state;
    state.front_m = geometry::Point(front.x, front.y);
    state.angle_deg = libsumo::Vehicle::getAngle(id);
    state.speed_mps = libsumo::Vehicle::getSpeed(id);
    state.lateral_speed_mps = libsumo::Vehicle::getLateralSpeed(id);
    state.lane_id = libsumo::Vehicle::getLaneID(id);
    return state;
  });
}

VehicleRoad LibsumoSimulator::vehicle_road(const std::string& id) const {
  require_running("vehicle_road");
  return guarded("vehicle query", config_.error_log, [&] {
    return VehicleRoad{libsumo::Vehicle::getRoadID(id), libsumo::Vehicle::getLaneIndex(id)};
  });
}

std::optional<Leader> LibsumoSimulator::leader(const std::string& id, double max_distance_m) const {
  require_running("leader");
  return guarded("leader query", config_.error_log, [&]() -> std::optional<Leader> {
    const auto [leader_id, distance_m] = libsumo::Vehicle::getLeader(id, max_distance_m);
    if (leader_id.empty()) return std::nullopt;
    // SUMO measures from the follower's front bumper plus its minGap to the leader's rear bumper.
    return Leader{leader_id, distance_m + libsumo::Vehicle::getMinGap(id)};
  });
}

std::vector<std::string> LibsumoSimulator::teleported_ids() const {
  require_running("teleported_ids");
  return guarded("teleport list", config_.error_log, [] { return libsumo::Simulation::getStartingTeleportIDList(); });
}

std::vector<std::string> LibsumoSimulator::arrived_ids() const {
  require_running("arrived_ids");
  return guarded("arrival list", config_.error_log, [] { return libsumo::Simulation::getArrivedIDList(); });
}

std::vector<std::string> LibsumoSimulator::colliding_ids() const {
  require_running("colliding_ids");
  return guarded("collision list", config_.error_log, [] { return libsumo::Simulation::getCollidingVehiclesIDList(); });
}

std::size_t LibsumoSimulator::expected_vehicle_count() const {
  require_running("expected_vehicle_count");
  return static_cast<std::size_t>(
      guarded("vehicle count", config_.error_log, [] { return libsumo::Simulation::getMinExpectedNumber(); }));
}

std::string LibsumoSimulator::engine_version() const {
  // getVersion works without a running simulation: it reports the linked library.
  return guarded("version query", config_.error_log, [] { return libsumo::Simulation::getVersion().second; });
}

void LibsumoSimulator::add_vehicle(const ScriptedVehicle& vehicle) {
  require_running("add_vehicle");
  guarded("failed to add a scripted vehicle", config_.error_log, [&] {
    const std::string route_id = "route_of_" + vehicle.id;
    libsumo::Route::add(route_id, vehicle.route_edges);
    libsumo::Vehicle::add(vehicle.id, route_id, vehicle.type_id, fmt::format("{}", vehicle.depart_s),
                          fmt::format("{}", vehicle.depart_lane), fmt::format("{}", vehicle.depart_pos_m),
                          fmt::format("{}", vehicle.depart_speed_mps));
  });
}

void LibsumoSimulator::set_lane_change_mode(const std::string& id, int mode) {
  require_running("set_lane_change_mode");
  guarded("failed to set the lane change mode", config_.error_log,
          [&] { libsumo::Vehicle::setLaneChangeMode(id, mode); });
}

void LibsumoSimulator::change_lane(const std::string& id, int lane_index, double hold_s) {
  require_running("change_lane");
  guarded("failed to request a lane change", config_.error_log,
          [&] { libsumo::Vehicle::changeLane(id, lane_index, hold_s); });
}

void LibsumoSimulator::change_speed(const std::string& id, double speed_mps, double duration_s) {
  require_running("change_speed");
  check_speed_change(speed_mps, duration_s);
  require_on_road(id);
  guarded("failed to change a speed", config_.error_log,
          [&] { libsumo::Vehicle::slowDown(id, speed_mps, duration_s); });
}

void LibsumoSimulator::release_speed(const std::string& id) {
  require_running("release_speed");
  require_on_road(id);
  guarded("failed to release a speed", config_.error_log, [&] { libsumo::Vehicle::setSpeed(id, -1); });
}

void LibsumoSimulator::require_on_road(const std::string& id) const {
  const std::vector<std::string> ids = vehicle_ids();
  if (std::find(ids.begin(), ids.end(), id) == ids.end())
    throw MissingIdError(fmt::format("SUMO: no vehicle {} on the road at t={}", id, time_s()));
}

}  // namespace actseq::sim
