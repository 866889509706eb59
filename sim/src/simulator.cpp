// SimulatorConfig validation, the SUMO -> actseq pose conventions and the checks of the control calls.
#include "actseq/sim/simulator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <string_view>
#include <utility>

#include "actseq/core/error.hpp"

namespace actseq::sim {

void check_extra_sumo_options(const std::vector<std::string>& options) {
  // Options that would break the ground truth, hang (waiting for a TraCI client), or make SUMO print and skip the
  // simulation; and those actseq sets itself.
  static const std::vector<std::pair<std::string_view, std::string_view>> refused{
      {"--lateral-resolution", "it replaces the continuous lane changes (--lanechange.duration) the truth relies on"},
      {"--remote-port", "SUMO would wait for a TraCI client"},
      {"--help", "SUMO would print help instead of simulating"},
      {"-?", "SUMO would print help instead of simulating"},
      {"--version", "SUMO would print its version instead of simulating"},
      {"-V", "SUMO would print its version instead of simulating"},
      {"--print-options", "SUMO would print its options on the console"},
      {"--save-configuration", "SUMO would write a configuration instead of simulating"},
      {"-C", "SUMO would write a configuration instead of simulating"},
      {"--save-template", "SUMO would write a template instead of simulating"},
      {"--configuration-file", "actseq builds the whole command line"},
      {"-c", "actseq builds the whole command line"}};
  static const std::vector<std::string_view> owned{"--net-file",
                                                   "-n",
                                                   "--route-files",
                                                   "-r",
                                                   "--additional-files",
                                                   "-a",
                                                   "--step-length",
                                                   "--begin",
                                                   "-b",
                                                   "--end",
                                                   "-e",
                                                   "--seed",
                                                   "--lanechange.duration",
                                                   "--error-log",
                                                   "--log",
                                                   "-l",
                                                   "--message-log"};
  for (const std::string& option : options) {
    const std::string_view name = std::string_view(option).substr(0, option.find('='));
    for (const auto& [bad, why] : refused)
      if (name == bad) throw ConfigError(fmt::format("SUMO option {} is not allowed: {}", name, why));
    for (const std::string_view mine : owned)
      if (name == mine)
        throw ConfigError(fmt::format("SUMO option {} is set by actseq itself; use the scenario fields instead", name));
  }
}

void SimulatorConfig::validate() const {
  if (!(step_length_s > 0 && step_length_s <= 1.0))
    throw ConfigError(fmt::format("simulator step length must be in (0, 1] s, got {}", step_length_s));
  if (!(end_s > 0 && std::isfinite(end_s)))
    throw ConfigError(fmt::format("simulation end time must be a positive number of seconds, got {}", end_s));
  // DESIGN.md: lane changes must take time, or a lane change is a one-step jump no labeler could see.
  if (!(lane_change_duration_s > 0 && std::isfinite(lane_change_duration_s)))
    throw ConfigError(fmt::format("lane change duration must be > 0 s, got {}", lane_change_duration_s));
  const auto require_file = [](const std::filesystem::path& path, const char* what) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
      throw InputError(path.string(), std::nullopt, fmt::format("{} does not exist or is not a file", what));
  };
  require_file(net_file, "SUMO network");
  for (const auto& file : route_files) require_file(file, "SUMO route file");
  for (const auto& file : additional_files) require_file(file, "SUMO additional file");
  check_extra_sumo_options(extra_options);
}

geometry::Point vehicle_centre(const geometry::Point& front_m, double heading_rad, double length_m) {
  return front_m - 0.5 * length_m * geometry::Point(std::cos(heading_rad), std::sin(heading_rad));
}

double heading_from_sumo_angle(double angle_deg) {
  return geometry::wrap_angle((90.0 - angle_deg) * std::numbers::pi / 180.0);
}

void check_speed_change(double speed_mps, double duration_s) {
  if (!std::isfinite(speed_mps) || speed_mps < 0)
    throw ConfigError(fmt::format("change_speed: speed must be finite and >= 0 m/s, got {}", speed_mps));
  if (!std::isfinite(duration_s) || duration_s < 0)
    throw ConfigError(fmt::format("change_speed: duration must be finite and >= 0 s, got {}", duration_s));
}

}  // namespace actseq::sim
