// Scenario -> SUMO files: netconvert / netgenerate for the (rotated) network, XML for types and flows,
// randomTrips.py for random demand. Everything lands in the run's work folder; nothing is written elsewhere.
#include "actseq/sim/scenario_build.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <random>
#include <set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/sim/layout_generator.hpp"
#include "external_tool.hpp"

namespace actseq::sim {

namespace {

// splitmix64 finaliser: one independent stream seed per purpose from the run seed.
std::uint64_t derive(std::uint64_t seed, std::uint64_t purpose) {
  std::uint64_t x = seed + 0x9e3779b97f4a7c15ULL * (purpose + 1);
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double draw(const Range& range, std::uint64_t stream_seed) {
  if (range.min == range.max) return range.min;
  std::mt19937_64 rng(stream_seed);
  return std::uniform_real_distribution<double>(range.min, range.max)(rng);
}

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string vtypes_xml(const Scenario& scenario) {
  std::string xml = "<additional>\n  <vTypeDistribution id=\"mix\">\n";
  for (const VehicleType& type : scenario.vehicle_types) {
    xml += fmt::format("    <vType id=\"{}\" vClass=\"{}\" probability=\"{}\"", xml_escape(type.id),
                       xml_escape(type.vclass), type.probability);
    for (const auto& [key, value] : type.attributes) xml += fmt::format(" {}=\"{}\"", key, xml_escape(value));
    xml += "/>\n";
  }
  xml += "  </vTypeDistribution>\n</additional>\n";
  return xml;
}

std::string flows_xml(const Scenario& scenario, double duration_s) {
  std::vector<std::size_t> order(scenario.flows.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  // SUMO reads route files incrementally and wants them sorted by departure.
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return scenario.flows[a].begin_s.value_or(0) < scenario.flows[b].begin_s.value_or(0);
  });
  std::string xml = "<routes>\n";
  for (const std::size_t i : order) {
    const Flow& flow = scenario.flows[i];
    const double begin = flow.begin_s.value_or(0);
    const double end = std::min(flow.end_s.value_or(duration_s), duration_s);
    if (end <= begin) continue;  // the run is shorter than the flow's start
    // probability = per-second insertion chance: random (binomial) arrivals with the requested mean rate.
    xml += fmt::format("  <flow id=\"f{}\" type=\"{}\" from=\"{}\" to=\"{}\"", i, xml_escape(flow.type.value_or("mix")),
                       xml_escape(flow.from), xml_escape(flow.to));
    if (!flow.via.empty()) {
      std::string via;
      for (const std::string& edge : flow.via) via += (via.empty() ? "" : " ") + edge;
      xml += fmt::format(" via=\"{}\"", xml_escape(via));
    }
    xml +=
        fmt::format(" begin=\"{}\" end=\"{}\" probability=\"{}\" departLane=\"{}\" departSpeed=\"{}\"/>\n", begin, end,
                    flow.vehicles_per_hour / 3600.0, xml_escape(flow.depart_lane), xml_escape(flow.depart_speed));
  }
  xml += "</routes>\n";
  return xml;
}

// Normal (non-internal) edges of the network: lane ids are "<edge>_<index>".
std::set<std::string, std::less<>> edges_of(const map::LaneGraph& graph) {
  std::set<std::string, std::less<>> edges;
  for (const map::Lane& lane : graph.lanes()) {
    if (lane.external_id.starts_with(':')) continue;
    const std::size_t underscore = lane.external_id.rfind('_');
    if (underscore != std::string::npos) edges.insert(lane.external_id.substr(0, underscore));
  }
  return edges;
}

void check_flow_edges(const Scenario& scenario, const map::LaneGraph& graph, const std::filesystem::path& net_file) {
  const auto edges = edges_of(graph);
  std::vector<std::string> problems;
  for (std::size_t i = 0; i < scenario.flows.size(); ++i) {
    const Flow& flow = scenario.flows[i];
    std::vector<std::string> used{flow.from, flow.to};
    used.insert(used.end(), flow.via.begin(), flow.via.end());
    for (const std::string& edge : used)
      if (!edges.contains(edge)) problems.push_back(fmt::format("flows[{}] uses edge '{}'", i, edge));
  }
  if (!problems.empty())
    throw InputError(scenario.file.string(), std::nullopt,
                     fmt::format("edges not in the network {}: {}", net_file.string(), join_problems(problems)));
}

// A drawn layout's plain XML, written into the work folder and then built like a plain network.
PlainNetwork write_layout_files(const GeneratedLayout& layout, const std::filesystem::path& work_dir) {
  PlainNetwork plain;
  plain.nodes = work_dir / "layout.nod.xml";
  plain.edges = work_dir / "layout.edg.xml";
  plain.connections = work_dir / "layout.con.xml";
  write_file_atomically(plain.nodes, layout.nodes_xml);
  write_file_atomically(plain.edges, layout.edges_xml);
  write_file_atomically(*plain.connections, layout.connections_xml);
  write_file_atomically(work_dir / "layout.json", layout.description_json + "\n");
  return plain;
}

void run_network_tools(const NetworkRecipe& recipe, const RunDraws& draws, const std::filesystem::path& work_dir,
                       const std::filesystem::path& net_file, const GeneratedLayout* layout) {
  std::vector<std::string> netconvert{"netconvert"};
  std::optional<PlainNetwork> drawn;
  if (layout) drawn = write_layout_files(*layout, work_dir);
  const PlainNetwork* plain = drawn ? &*drawn : std::get_if<PlainNetwork>(&recipe.source);
  if (plain) {
    netconvert.insert(netconvert.end(), {"--node-files", plain->nodes.string(), "--edge-files", plain->edges.string()});
    if (plain->connections) netconvert.insert(netconvert.end(), {"--connection-files", plain->connections->string()});
    if (plain->types) netconvert.insert(netconvert.end(), {"--type-files", plain->types->string()});
  } else {
    // netgenerate cannot rotate: generate axis-aligned, then let netconvert rotate the SUMO network.
    const auto& generated = std::get<GeneratedNetwork>(recipe.source);
    const std::filesystem::path raw = work_dir / "generated.net.xml";
    std::vector<std::string> netgenerate{"netgenerate"};
    netgenerate.insert(netgenerate.end(), generated.options.begin(), generated.options.end());
    netgenerate.insert(netgenerate.end(),
                       {"--seed", std::to_string(draws.network_seed % 2147483647u), "--output-file", raw.string()});
    detail::run_tool(netgenerate, work_dir / "netgenerate.log");
    netconvert.insert(netconvert.end(), {"--sumo-net-file", raw.string()});
  }
  netconvert.insert(netconvert.end(), {"--proj.rotate", fmt::format("{}", draws.rotate_deg)});
  netconvert.insert(netconvert.end(), recipe.netconvert_options.begin(), recipe.netconvert_options.end());
  netconvert.insert(netconvert.end(), {"--output-file", net_file.string()});
  detail::run_tool(netconvert, work_dir / "netconvert.log");
}

std::filesystem::path build_random_trips(const Scenario& scenario, const RunDraws& draws, double duration_s,
                                         const std::filesystem::path& work_dir, const std::filesystem::path& net_file,
                                         const std::filesystem::path& vtypes_file) {
  const RandomTrips& trips = *scenario.random_trips;
  const std::filesystem::path script = detail::ensure_sumo_home() / "tools" / "randomTrips.py";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(script, ec))
    throw ExternalError(
        fmt::format("randomTrips.py not found at {} (Debian package sumo-tools; or set SUMO_HOME)", script.string()));
  std::filesystem::path routes = work_dir / "trips.rou.xml";
  std::vector<std::string> command{
      "python3", script.string(), "--net-file", net_file.string(),
      // --validate routes every trip with duarouter: unroutable ones are dropped here, not in SUMO
      "--output-trip-file", (work_dir / "trips.xml").string(), "--route-file", routes.string(), "--validate",
      // duarouter would copy the vTypes into the routes; SUMO already has them from vtypes.add.xml
      "--vtype-output", (work_dir / "trips.vtypes.xml").string(), "--additional-file", vtypes_file.string(), "--seed",
      std::to_string(draws.trips_seed % 2147483647u), "--begin", "0", "--end", fmt::format("{}", duration_s),
      "--period", fmt::format("{}", trips.period_s), "--fringe-factor", fmt::format("{}", trips.fringe_factor),
      "--min-distance", fmt::format("{}", trips.min_distance_m), "--prefix", "rt", "--trip-attributes",
      fmt::format("type=\"mix\" departLane=\"{}\" departSpeed=\"{}\"", xml_escape(trips.depart_lane),
                  xml_escape(trips.depart_speed))};
  if (trips.binomial) command.insert(command.end(), {"--binomial", std::to_string(*trips.binomial)});
  detail::run_tool(command, work_dir / "randomTrips.log");
  if (!std::filesystem::is_regular_file(routes, ec))
    throw ExternalError(
        fmt::format("randomTrips.py wrote no routes (see {})", (work_dir / "randomTrips.log").string()));
  return routes;
}

}  // namespace

std::optional<GeneratedLayout> draw_layout(const Scenario& scenario, const RunDraws& draws) {
  const auto* recipe = std::get_if<LayoutRecipe>(&scenario.network.source);
  if (!recipe) return std::nullopt;
  return generate_layout(*recipe, draws.network_seed);
}

std::filesystem::path build_network(const Scenario& scenario, const RunDraws& draws,
                                    const std::filesystem::path& work_dir, const GeneratedLayout* layout) {
  std::error_code ec;
  std::filesystem::create_directories(work_dir, ec);
  if (ec) throw IoError(fmt::format("cannot create {}: {}", work_dir.string(), ec.message()));
  detail::ensure_sumo_home();
  std::optional<GeneratedLayout> drawn;
  if (!layout && std::holds_alternative<LayoutRecipe>(scenario.network.source)) {
    drawn = draw_layout(scenario, draws);
    layout = &*drawn;
  }
  std::filesystem::path net_file = work_dir / "network.net.xml";
  run_network_tools(scenario.network, draws, work_dir, net_file, layout);
  return net_file;
}

RunDraws draw_run_values(const Scenario& scenario, std::uint64_t seed) {
  RunDraws draws;
  draws.seed = seed;
  draws.sumo_seed = derive(seed, 0) % 2147483647u;
  draws.network_seed = scenario.network.seed.value_or(derive(seed, 1) % 2147483647u);
  draws.trips_seed = derive(seed, 2) % 2147483647u;
  draws.noise_seed = derive(seed, 3);
  draws.lane_change_duration_s = draw(scenario.lane_change_duration_s, derive(seed, 4));
  draws.rotate_deg = draw(scenario.network.rotate_deg, derive(seed, 5));
  return draws;
}

PreparedScenario prepare_scenario(const Scenario& scenario, std::uint64_t seed, double duration_s,
                                  const std::filesystem::path& work_dir) {
  scenario.validate();
  if (!(duration_s > 0)) throw ConfigError(fmt::format("duration must be > 0 s, got {}", duration_s));
  PreparedScenario prepared;
  prepared.draws = draw_run_values(scenario, seed);
  prepared.duration_s = duration_s;
  const std::optional<GeneratedLayout> layout = draw_layout(scenario, prepared.draws);
  prepared.net_file = build_network(scenario, prepared.draws, work_dir, layout ? &*layout : nullptr);
  prepared.graph = map::read_sumo_net(prepared.net_file);
  // A drawn layout brings its flows: every entry-exit pair, starting on a random lane (often the wrong one).
  Scenario with_flows = scenario;
  if (layout) {
    prepared.layout_json = layout->description_json;
    for (const LayoutFlow& f : layout->flows) with_flows.flows.push_back(Flow{f.from, f.to, {}, f.vehicles_per_hour});
  }
  check_flow_edges(with_flows, prepared.graph, prepared.net_file);

  const std::filesystem::path vtypes = work_dir / "vtypes.add.xml";
  write_file_atomically(vtypes, vtypes_xml(scenario));

  SimulatorConfig& config = prepared.config;
  config.net_file = prepared.net_file;
  config.additional_files = {vtypes};
  if (!with_flows.flows.empty()) {
    const std::filesystem::path flows = work_dir / "flows.rou.xml";
    write_file_atomically(flows, flows_xml(with_flows, duration_s));
    config.route_files.push_back(flows);
  }
  if (scenario.random_trips)
    config.route_files.push_back(
        build_random_trips(scenario, prepared.draws, duration_s, work_dir, prepared.net_file, vtypes));
  config.step_length_s = scenario.step_s;
  config.end_s = duration_s;
  config.seed = prepared.draws.sumo_seed;
  config.lane_change_duration_s = prepared.draws.lane_change_duration_s;
  config.error_log = work_dir / "sumo.log";
  config.extra_options = scenario.sumo_options;
  return prepared;
}

}  // namespace actseq::sim
