// Scenario files (JSON, see scenarios/README.md): network recipe, traffic demand, duration, seed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "actseq/sim/driver_behaviour.hpp"
#include "actseq/sim/layout_recipe.hpp"  // Range, LayoutRecipe

namespace actseq::sim {

// Network from SUMO plain XML (netconvert -n -e -x): used where turn lanes must be reached by real lane changes.
struct PlainNetwork {
  std::filesystem::path nodes;  // absolute (resolved against the scenario's folder)
  std::filesystem::path edges;
  std::optional<std::filesystem::path> connections;  // explicit lane-to-lane connections
  std::optional<std::filesystem::path> types;
};

// Network from netgenerate options (grid, spider, random), e.g. {"--grid", "--grid.number", "4"}.
struct GeneratedNetwork {
  std::vector<std::string> options;
};

struct NetworkRecipe {
  // LayoutRecipe: actseq draws the plain XML from the run's network seed (layout_generator.hpp), and the flows.
  std::variant<PlainNetwork, GeneratedNetwork, LayoutRecipe> source;
  Range rotate_deg{17, 17};                     // never 0: axis-aligned roads give the heading away
  std::vector<std::string> netconvert_options;  // e.g. {"--no-turnarounds"}
  std::optional<std::uint64_t> seed;            // netgenerate --seed; unset: the run's seed (network varies)
};

struct VehicleType {
  std::string id;
  std::string vclass = "passenger";  // passenger, truck, bus, delivery
  double probability = 1.0;          // weight in the type mix (normalised over all types)
  // SUMO vType attributes (allow-listed: see scenario.cpp), e.g. {"lcSpeedGain", "2.5"}, {"speedFactor",
  // "normc(1,0.1,0.2,2)"}.
  std::map<std::string, std::string> attributes;
};

// Vehicles from `from` to `to` (SUMO routes them on insertion), random arrivals (probability per second).
struct Flow {
  std::string from;
  std::string to;
  std::vector<std::string> via;
  double vehicles_per_hour = 300;
  std::optional<double> begin_s;       // default 0
  std::optional<double> end_s;         // default: the run's duration
  std::string depart_lane = "random";  // SUMO departLane: random, free, best, allowed, first or a lane index
  std::string depart_speed = "max";    // SUMO departSpeed: max, desired, random, speedLimit or m/s
  std::optional<std::string> type;     // one vehicle type id; default: the type mix
};

// randomTrips.py demand (validated with duarouter so every trip has a route).
struct RandomTrips {
  double period_s = 1.0;          // mean time between departures over the whole network
  std::optional<int> binomial;    // randomTrips --binomial N: random departures per period
  double fringe_factor = 5.0;     // weight of edges at the network boundary as origins / destinations
  double min_distance_m = 200.0;  // origin and destination at least this far apart
  std::string depart_lane = "best";
  std::string depart_speed = "max";
};

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;  // where it was read from (empty when parsed from text)
  std::uint64_t seed = 1;
  double duration_s = 300;
  double step_s = 0.1;
  Range lane_change_duration_s{2.0, 5.0};  // drawn per run from the seed (DESIGN.md: vary it between runs)
  NetworkRecipe network;
  std::vector<VehicleType> vehicle_types;
  std::vector<Flow> flows;
  std::optional<RandomTrips> random_trips;
  std::vector<std::string> sumo_options;  // extra SUMO options, e.g. {"--time-to-teleport", "120"}
  // How the recording departs from SUMO's path (the CLI starts RunOptions::noise.driver from it).
  DriverBehaviourParams driver_behaviour;

  void validate() const;  // throws ConfigError naming the scenario and the field
};

// Strict: unknown keys, wrong types and out-of-range values are InputErrors naming the file (and line for JSON
// syntax). Relative network paths are resolved against `base_dir`; a missing network file is an InputError.
Scenario parse_scenario(std::string_view json_text, const std::string& source, const std::filesystem::path& base_dir);
Scenario read_scenario(const std::filesystem::path& path);

}  // namespace actseq::sim
