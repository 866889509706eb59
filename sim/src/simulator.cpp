// SimulatorConfig validation and the SUMO -> actseq pose conventions.
#include "actseq/sim/simulator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "actseq/core/error.hpp"

namespace actseq::sim {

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
  for (const std::string& option : extra_options) {
    // The continuous lane change model and the sublane model do not mix (DESIGN.md).
    if (option.starts_with("--lateral-resolution"))
      throw ConfigError("SUMO option --lateral-resolution is not allowed: it replaces the continuous lane changes "
                        "(--lanechange.duration) the ground truth relies on");
    for (const char* owned : {"--step-length", "--lanechange.duration", "--seed", "--end", "--net-file",
                              "--route-files", "--additional-files", "--error-log"}) {
      if (option == owned)
        throw ConfigError(fmt::format("SUMO option {} is set by actseq itself; use the scenario fields instead", option));
    }
  }
}

geometry::Point vehicle_centre(const geometry::Point& front_m, double heading_rad, double length_m) {
  return front_m - 0.5 * length_m * geometry::Point(std::cos(heading_rad), std::sin(heading_rad));
}

double heading_from_sumo_angle(double angle_deg) {
  return geometry::wrap_angle((90.0 - angle_deg) * std::numbers::pi / 180.0);
}

}  // namespace actseq::sim
