// SUMO .net.xml -> LaneGraph: normal and internal lanes usable by passenger cars, successors from <connection>.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/map/readers.hpp"
#include "reader_common.hpp"

namespace actseq::map {

namespace {

constexpr double kSumoDefaultLaneWidthM = 3.2;  // SUMO's default when a lane has no width attribute

enum class EdgeKind { normal, internal, dropped };

struct SumoLane {
  std::string id;
  std::size_t edge = 0;  // index into the edge list
  std::int64_t index = 0;
  bool kept = false;  // false: not for passenger cars, or on a crossing / walking area
  std::vector<geometry::Point> shape;
  double width_m = kSumoDefaultLaneWidthM;
  // Filled from the connections:
  std::vector<std::size_t> successors;
  std::optional<TurnDirection> turn_through;  // dir of a connection with via= this lane
  std::optional<TurnDirection> turn_from;     // dir of a connection leaving this (internal) lane
};

struct SumoEdge {
  std::string id;
  EdgeKind kind = EdgeKind::normal;
  std::map<std::int64_t, std::size_t> lanes_by_index;  // lane index attribute -> SumoLane
};

EdgeKind edge_kind(const detail::XmlDocument& xml, const pugi::xml_node& edge, const std::string& id) {
  const auto function = xml.optional(edge, "function");
  if (!function || *function == "normal") return EdgeKind::normal;
  if (*function == "internal") return EdgeKind::internal;
  // Pedestrian crossings and walking areas carry no cars; TAZ connectors are not roads.
  if (*function == "crossing" || *function == "walkingarea" || *function == "connector") return EdgeKind::dropped;
  xml.fail(edge, fmt::format("edge {}: unknown function \"{}\"", id, *function));
}

bool contains_word(std::string_view list, std::string_view word) {
  while (!list.empty()) {
    const std::size_t space = list.find_first_of(" \t");
    const std::string_view token = list.substr(0, space);
    if (token == word) return true;
    if (space == std::string_view::npos) break;
    list.remove_prefix(space + 1);
  }
  return false;
}

// SUMO vehicle-class permissions: an allow list wins over a disallow list; both default to "everything".
bool passenger_cars_allowed(const detail::XmlDocument& xml, const pugi::xml_node& lane) {
  if (const auto allow = xml.optional(lane, "allow"))
    return contains_word(*allow, "passenger") || contains_word(*allow, "all");
  if (const auto disallow = xml.optional(lane, "disallow"))
    return !(contains_word(*disallow, "passenger") || contains_word(*disallow, "all"));
  return true;
}

// "x,y x,y,z ..." -> points (z ignored); every number must be finite.
std::vector<geometry::Point> parse_shape(const detail::XmlDocument& xml, const pugi::xml_node& lane,
                                         const std::string& lane_id) {
  const std::string context = "lane " + lane_id;
  std::string_view text = xml.required(lane, "shape", context);
  std::vector<geometry::Point> points;
  while (true) {
    text = trim(text);
    if (text.empty()) break;
    const std::size_t space = text.find_first_of(" \t\r\n");
    const std::string_view token = text.substr(0, space);
    text = space == std::string_view::npos ? std::string_view() : text.substr(space);
    // "x,y" or "x,y,z": two or three comma-separated finite numbers.
    std::array<double, 3> numbers{};
    std::size_t count = 0;
    bool well_formed = true;
    for (std::string_view rest = token;;) {
      const std::size_t comma = rest.find(',');
      const auto number = parse_finite_double(rest.substr(0, comma));
      if (!number || count == numbers.size()) {
        well_formed = false;
        break;
      }
      numbers[count++] = *number;
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
    if (!well_formed || count < 2) xml.fail(lane, fmt::format("{}: bad shape point \"{}\"", context, token));
    points.emplace_back(numbers[0], numbers[1]);
  }
  return points;
}

std::size_t distinct_points(const std::vector<geometry::Point>& line) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < line.size(); ++i)
    if (i == 0 || (line[i] - line[i - 1]).squaredNorm() > 1e-12) ++count;
  return count;
}

TurnDirection turn_of_dir(const detail::XmlDocument& xml, const pugi::xml_node& connection, std::string_view dir) {
  if (dir == "s" || dir == "invalid") return TurnDirection::none;
  if (dir == "l" || dir == "L") return TurnDirection::left;
  if (dir == "r" || dir == "R") return TurnDirection::right;
  if (dir == "t") return TurnDirection::uturn;
  xml.fail(connection, fmt::format("connection: unknown dir \"{}\"", dir));
}

// Internal edge ":J_3" belongs to junction "J" (junction ids may contain '_', the link number never does).
std::string junction_of_internal_edge(std::string_view edge_id) {
  if (!edge_id.empty() && edge_id.front() == ':') edge_id.remove_prefix(1);
  const std::size_t last = edge_id.rfind('_');
  return std::string(last == std::string_view::npos ? edge_id : edge_id.substr(0, last));
}

class SumoNetReader {
 public:
  SumoNetReader(std::string_view text, const std::string& source) : xml_(text, source) {
    xml_.require_root("net", "SUMO network");
  }

  LaneGraph read(const MapReadOptions& options) {
    read_junctions();
    read_edges();
    read_connections();
    return build(options);
  }

 private:
  void read_junctions() {
    for (const pugi::xml_node junction : xml_.root().children("junction"))
      junction_types_[std::string(xml_.required(junction, "id", "junction"))] = junction.attribute("type").value();
  }

  void read_edges() {
    for (const pugi::xml_node edge_node : xml_.root().children("edge")) {
      SumoEdge edge;
      edge.id = std::string(xml_.required(edge_node, "id", "edge"));
      edge.kind = edge_kind(xml_, edge_node, edge.id);
      const std::size_t edge_number = edges_.size();
      if (!edge_by_id_.emplace(edge.id, edge_number).second)
        xml_.fail(edge_node, fmt::format("edge {}: duplicate edge id", edge.id));
      for (const pugi::xml_node lane_node : edge_node.children("lane")) {
        SumoLane lane;
        lane.id = std::string(xml_.required(lane_node, "id", "edge " + edge.id));
        lane.edge = edge_number;
        lane.index = xml_.integer(lane_node, "index", "lane " + lane.id);
        lane.kept = edge.kind != EdgeKind::dropped && passenger_cars_allowed(xml_, lane_node);
        if (lane.kept) {  // geometry of lanes we drop is never used, so it is not checked either
          lane.shape = parse_shape(xml_, lane_node, lane.id);
          if (lane_node.attribute("width")) {
            lane.width_m = xml_.finite_double(lane_node, "width", "lane " + lane.id);
            if (!(lane.width_m > 0)) xml_.fail(lane_node, fmt::format("lane {}: width must be positive", lane.id));
          }
          if (edge.kind == EdgeKind::normal && distinct_points(lane.shape) < 2)
            xml_.fail(lane_node, fmt::format("lane {}: shape needs two distinct points", lane.id));
        }
        const std::size_t lane_number = lanes_.size();
        if (!lane_by_id_.emplace(lane.id, lane_number).second)
          xml_.fail(lane_node, fmt::format("lane {}: duplicate lane id", lane.id));
        if (!edge.lanes_by_index.emplace(lane.index, lane_number).second)
          xml_.fail(lane_node,
                    fmt::format("lane {}: edge {} already has a lane with index {}", lane.id, edge.id, lane.index));
        lanes_.push_back(std::move(lane));
      }
      edges_.push_back(std::move(edge));
    }
  }

  // The lane `index` of edge `edge_id`; throws if either does not exist.
  std::size_t lane_of_edge(const pugi::xml_node& connection, std::string_view edge_id, std::int64_t index) const {
    const auto edge_it = edge_by_id_.find(std::string(edge_id));
    if (edge_it == edge_by_id_.end()) xml_.fail(connection, fmt::format("connection: unknown edge {}", edge_id));
    const SumoEdge& edge = edges_[edge_it->second];
    const auto lane_it = edge.lanes_by_index.find(index);
    if (lane_it == edge.lanes_by_index.end())
      xml_.fail(connection, fmt::format("connection: edge {} has no lane {}", edge_id, index));
    return lane_it->second;
  }

  void read_connections() {
    for (const pugi::xml_node connection : xml_.root().children("connection")) {
      const std::string_view from_edge = xml_.required(connection, "from", "connection");
      const std::string_view to_edge = xml_.required(connection, "to", "connection");
      const std::size_t from = lane_of_edge(connection, from_edge, xml_.integer(connection, "fromLane", "connection"));
      const std::size_t to = lane_of_edge(connection, to_edge, xml_.integer(connection, "toLane", "connection"));
      const TurnDirection turn = turn_of_dir(xml_, connection, xml_.required(connection, "dir", "connection"));
      std::optional<std::size_t> via;
      if (const auto via_id = xml_.optional(connection, "via")) {
        const auto it = lane_by_id_.find(std::string(*via_id));
        if (it == lane_by_id_.end()) xml_.fail(connection, fmt::format("connection: unknown via lane {}", *via_id));
        via = it->second;
      }
      // A connection touching a lane cars may not use (sidewalk, crossing, bike lane) is not a car path.
      if (!lanes_[from].kept || !lanes_[to].kept || (via && !lanes_[*via].kept)) continue;
      if (edges_[lanes_[from].edge].kind == EdgeKind::internal && !lanes_[from].turn_from)
        lanes_[from].turn_from = turn;
      if (via) {
        if (!lanes_[*via].turn_through) lanes_[*via].turn_through = turn;
        add_successor(from, *via);  // the via lane's own onward connection links it further
      } else {
        add_successor(from, to);
      }
    }
  }

  void add_successor(std::size_t from, std::size_t to) {
    auto& list = lanes_[from].successors;
    if (std::find(list.begin(), list.end(), to) == list.end()) list.push_back(to);
  }

  // Zero-length internal lanes (junctions without extent) are bypassed: their predecessors lead straight on.
  bool bypassed(const SumoLane& lane) const {
    return lane.kept && edges_[lane.edge].kind == EdgeKind::internal && distinct_points(lane.shape) < 2;
  }

  std::vector<std::string> successor_ids(const SumoLane& lane) const {
    std::vector<std::string> ids;
    std::vector<std::size_t> pending(lane.successors.rbegin(), lane.successors.rend());
    std::unordered_set<std::size_t> expanded;
    while (!pending.empty()) {
      const std::size_t next = pending.back();
      pending.pop_back();
      if (!bypassed(lanes_[next])) {
        if (std::find(ids.begin(), ids.end(), lanes_[next].id) == ids.end()) ids.push_back(lanes_[next].id);
      } else if (expanded.insert(next).second) {
        pending.insert(pending.end(), lanes_[next].successors.rbegin(), lanes_[next].successors.rend());
      }
    }
    return ids;
  }

  LaneGraph build(const MapReadOptions& options) {
    LaneGraphBuilder builder;
    for (const SumoLane& lane : lanes_) {
      if (!lane.kept || bypassed(lane)) continue;
      const SumoEdge& edge = edges_[lane.edge];
      LaneSpec spec;
      spec.external_id = lane.id;
      spec.centerline = lane.shape;
      spec.width_m = lane.width_m;
      spec.successors = successor_ids(lane);
      if (edge.kind == EdgeKind::internal) {
        spec.in_intersection = true;
        spec.turn = lane.turn_through.value_or(lane.turn_from.value_or(TurnDirection::none));
        const auto junction = junction_types_.find(junction_of_internal_edge(edge.id));
        // "traffic_light", "traffic_light_unregulated", "traffic_light_right_on_red"
        spec.has_traffic_control = junction != junction_types_.end() && junction->second.starts_with("traffic_light");
      }
      // Neighbours: the next kept lane by index on the same edge (SUMO lane 0 is the rightmost). The lanes of an
      // internal edge are the parallel lanes of one link group, and SUMO lets a lane change carry on across them.
      const auto self = edge.lanes_by_index.find(lane.index);
      for (auto it = std::next(self); it != edge.lanes_by_index.end(); ++it)
        if (lanes_[it->second].kept) {
          spec.left_neighbour = lanes_[it->second].id;
          break;
        }
      for (auto it = std::make_reverse_iterator(self); it != edge.lanes_by_index.rend(); ++it)
        if (lanes_[it->second].kept) {
          spec.right_neighbour = lanes_[it->second].id;
          break;
        }
      builder.add(std::move(spec));
    }
    if (builder.size() == 0)
      throw InputError(xml_.source(), std::nullopt, fmt::format("no lanes for cars among the {} lanes", lanes_.size()));
    return std::move(builder).build(options.build, xml_.source());
  }

  detail::XmlDocument xml_;
  std::unordered_map<std::string, std::string> junction_types_;
  std::vector<SumoEdge> edges_;
  std::unordered_map<std::string, std::size_t> edge_by_id_;
  std::vector<SumoLane> lanes_;
  std::unordered_map<std::string, std::size_t> lane_by_id_;
};

}  // namespace

LaneGraph parse_sumo_net(std::string_view text, const std::string& source, const MapReadOptions& options) {
  options.validate();
  return SumoNetReader(text, source).read(options);
}

LaneGraph read_sumo_net(const std::filesystem::path& path, const MapReadOptions& options) {
  return parse_sumo_net(read_file(path), path.string(), options);
}

}  // namespace actseq::map
