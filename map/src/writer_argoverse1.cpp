// LaneGraph -> Argoverse 1 vector-map XML (the layout read_argoverse1_xml reads), written atomically.
#include <fmt/format.h>

#include <algorithm>
#include <unordered_set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/parse.hpp"
#include "actseq/map/readers.hpp"

namespace actseq::map {

namespace {

// Argoverse ids are integers: keep an id that already is one (written the same way), renumber the others
// above the largest kept id, in lane-index order.
std::vector<std::string> argoverse_ids(const LaneGraph& graph) {
  std::vector<std::optional<std::int64_t>> kept(graph.size());
  std::unordered_set<std::int64_t> used;
  std::int64_t largest = 0;
  for (const Lane& lane : graph.lanes()) {
    const auto id = parse_int(lane.external_id);
    if (id && std::to_string(*id) == lane.external_id && used.insert(*id).second) {
      kept[lane.index.value()] = *id;
      largest = std::max(largest, *id);
    }
  }
  std::vector<std::string> ids;
  ids.reserve(graph.size());
  std::int64_t next = largest;
  for (const auto& id : kept) ids.push_back(std::to_string(id ? *id : ++next));
  return ids;
}

// AV1 has only LEFT, RIGHT and NONE: a u-turn is written as NONE (the only loss of a round trip besides width).
const char* turn_tag(TurnDirection turn) {
  switch (turn) {
    case TurnDirection::left:
      return "LEFT";
    case TurnDirection::right:
      return "RIGHT";
    case TurnDirection::none:
    case TurnDirection::uturn:
      return "NONE";
  }
  return "NONE";
}

const char* python_bool(bool value) { return value ? "True" : "False"; }

}  // namespace

std::string format_argoverse1_xml(const LaneGraph& graph, std::vector<std::string>* written_ids) {
  const std::vector<std::string> ids = argoverse_ids(graph);
  const auto neighbour = [&](const std::optional<LaneIndex>& n) { return n ? ids[n->value()] : std::string("None"); };
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ArgoverseVectorMap>\n";
  // Nodes first, numbered from 1 lane after lane; "{}" prints the shortest text that reads back exactly.
  std::int64_t node_id = 0;
  for (const Lane& lane : graph.lanes())
    for (const geometry::Point& p : lane.centerline)
      out += fmt::format("  <node id=\"{}\" x=\"{}\" y=\"{}\" />\n", ++node_id, p.x(), p.y());
  node_id = 0;
  for (const Lane& lane : graph.lanes()) {
    out += fmt::format("  <way lane_id=\"{}\">\n", ids[lane.index.value()]);
    out += fmt::format("    <tag k=\"has_traffic_control\" v=\"{}\" />\n", python_bool(lane.has_traffic_control));
    out += fmt::format("    <tag k=\"turn_direction\" v=\"{}\" />\n", turn_tag(lane.turn));
    out += fmt::format("    <tag k=\"is_intersection\" v=\"{}\" />\n", python_bool(lane.in_intersection));
    out += fmt::format("    <tag k=\"l_neighbor_id\" v=\"{}\" />\n", neighbour(lane.left_neighbour));
    out += fmt::format("    <tag k=\"r_neighbor_id\" v=\"{}\" />\n", neighbour(lane.right_neighbour));
    for (std::size_t k = 0; k < lane.centerline.size(); ++k) out += fmt::format("    <nd ref=\"{}\" />\n", ++node_id);
    for (LaneIndex p : lane.predecessors)
      out += fmt::format("    <tag k=\"predecessor\" v=\"{}\" />\n", ids[p.value()]);
    for (LaneIndex s : lane.successors) out += fmt::format("    <tag k=\"successor\" v=\"{}\" />\n", ids[s.value()]);
    out += "  </way>\n";
  }
  out += "</ArgoverseVectorMap>\n";
  if (written_ids) *written_ids = ids;
  return out;
}

std::vector<std::string> write_argoverse1_xml(const LaneGraph& graph, const std::filesystem::path& path) {
  std::vector<std::string> ids;
  const std::string text = format_argoverse1_xml(graph, &ids);
  write_file_atomically(path, text);
  return ids;
}

}  // namespace actseq::map
