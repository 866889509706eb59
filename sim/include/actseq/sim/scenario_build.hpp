// Turns a Scenario into SUMO input files (network via netconvert/netgenerate, demand) and a SimulatorConfig.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "actseq/map/lane_graph.hpp"
#include "actseq/sim/layout_generator.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/sim/simulator.hpp"

namespace actseq::sim {

// The per-run values drawn from one seed, each from its own derived stream (so changing one draw moves no other).
struct RunDraws {
  std::uint64_t seed = 1;
  std::uint64_t sumo_seed = 1;
  std::uint64_t network_seed = 1;  // netgenerate --seed (scenario network.seed if given)
  std::uint64_t trips_seed = 1;    // randomTrips.py --seed
  std::uint64_t noise_seed = 1;
  double lane_change_duration_s = 3.0;
  double rotate_deg = 17.0;
};
RunDraws draw_run_values(const Scenario& scenario, std::uint64_t seed);

// The layout a network.generated scenario draws for these run values (from draws.network_seed); nullopt for the
// other network kinds.
std::optional<GeneratedLayout> draw_layout(const Scenario& scenario, const RunDraws& draws);

// Only the network: work_dir/network.net.xml, rotated by draws.rotate_deg. Returns its path. A generated layout is
// drawn here unless `layout` (draw_layout's) is given; its plain XML and layout.json land in work_dir too.
std::filesystem::path build_network(const Scenario& scenario, const RunDraws& draws,
                                    const std::filesystem::path& work_dir, const GeneratedLayout* layout = nullptr);

struct PreparedScenario {
  RunDraws draws;
  double duration_s = 0;
  std::filesystem::path net_file;  // the rotated network SUMO runs on
  map::LaneGraph graph;            // read from net_file (internal lanes carry the connection's turn direction)
  SimulatorConfig config;
  std::string layout_json;  // a generated layout's description (family, what was drawn); empty for other kinds
};

// Writes into `work_dir` (created): network.net.xml, vtypes.add.xml, flows.rou.xml / trips.rou.xml and one log
// per tool. Flow edges are checked against the built network before SUMO sees them. Throws ExternalError if a
// SUMO tool fails (message carries the tool's error line), InputError for a flow on an edge the network lacks.
PreparedScenario prepare_scenario(const Scenario& scenario, std::uint64_t seed, double duration_s,
                                  const std::filesystem::path& work_dir);

}  // namespace actseq::sim
