// SUMO .net.xml -> LaneGraph: normal and internal lanes usable by passenger cars, successors from <connection>.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <span>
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
  bool kept = false;      // false: not for passenger cars, or on a crossing / walking area
  bool bypassed = false;  // a kept internal lane without extent (set when building, see SumoNetReader::build)
  std::vector<geometry::Point> shape;
  double width_m = kSumoDefaultLaneWidthM;
  // Filled from the connections:
  std::vector<std::size_t> successors;
  std::optional<TurnDirection> turn_through;  // dir of a connection with via= this lane
  std::optional<TurnDirection> turn_from;     // dir of a connection leaving this (internal) lane
};

struct SumoEdge {
  EdgeKind kind = EdgeKind::normal;
  bool has_traffic_control = false;  // an internal edge of a signalised junction
  // The edge's lanes by their index attribute: lanes_by_index_[first_lane, first_lane + lane_count) of the reader.
  std::size_t first_lane = 0;
  std::size_t lane_count = 0;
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

// Whitespace-separated tokens of a shape ("x,y x,y,z ..."), each a point.
std::size_t text_point_count(std::string_view text) {
  std::size_t count = 0;
  bool in_token = false;
  for (const char c : text) {
    const bool space = c == ' ' || c == '\t' || c == '\r' || c == '\n';
    if (!space && !in_token) ++count;
    in_token = !space;
  }
  return count;
}

// "x,y x,y,z ..." -> points (z ignored); every number must be finite.
// More than max_points points is refused before they are parsed (BuildOptions::max_lane_points says why).
std::vector<geometry::Point> parse_shape(const detail::XmlDocument& xml, const pugi::xml_node& lane,
                                         const std::string& lane_id, std::size_t max_points) {
  const std::string context = "lane " + lane_id;
  std::string_view text = xml.required(lane, "shape", context);
  std::vector<geometry::Point> points;
  // Points are ' '-separated: the count bounds the reservation and refuses a huge shape before any parsing.
  const auto separators = static_cast<std::size_t>(std::count(text.begin(), text.end(), ' '));
  if (separators >= max_points)
    if (const std::size_t count = text_point_count(text); count > max_points)
      xml.fail(lane,
               fmt::format("{}: shape of {} points, more than the {} a lane may have", context, count, max_points));
  points.reserve(std::min(separators + 1, max_points));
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
std::string_view junction_of_internal_edge(std::string_view edge_id) {
  if (!edge_id.empty() && edge_id.front() == ':') edge_id.remove_prefix(1);
  const std::size_t last = edge_id.rfind('_');
  return last == std::string_view::npos ? edge_id : edge_id.substr(0, last);
}

// Reads the XML tree into compact per-lane records (ids that only the tree needs stay views into its text), then
// frees the tree and its text before the lane graph and its spatial index are built: the two never coexist.
class SumoNetReader {
 public:
  SumoNetReader(std::string text, const std::string& source)
      : source_(source), xml_(std::in_place, std::move(text), source) {
    xml_->require_root("net", "SUMO network");
  }

  LaneGraph read(const MapReadOptions& options) {
    read_junctions();
    read_edges(options.build.max_lane_points);
    read_connections();
    release_xml();
    return build(options);
  }

 private:
  const detail::XmlDocument& xml() const { return *xml_; }

  void read_junctions() {
    // "traffic_light", "traffic_light_unregulated", "traffic_light_right_on_red"; a repeated id: the last one counts.
    for (const pugi::xml_node junction : xml().root().children("junction"))
      signalised_junctions_[xml().required(junction, "id", "junction")] =
          std::string_view(junction.attribute("type").value()).starts_with("traffic_light");
  }

  void read_edges(std::size_t max_lane_points) {
    // Counted first, so the lane records and id tables are allocated once instead of grown (a big net has 100k lanes).
    std::size_t edge_count = 0, lane_count = 0;
    for (const pugi::xml_node edge_node : xml().root().children("edge")) {
      ++edge_count;
      for ([[maybe_unused]] const pugi::xml_node lane_node : edge_node.children("lane")) ++lane_count;
    }
    edges_.reserve(edge_count);
    edge_by_id_.reserve(edge_count);
    lanes_.reserve(lane_count);
    lanes_by_index_.reserve(lane_count);
    lane_by_id_.reserve(lane_count);
    for (const pugi::xml_node edge_node : xml().root().children("edge")) {
      SumoEdge edge;
      const std::string_view edge_id = xml().required(edge_node, "id", "edge");
      const std::string edge_context = "edge " + std::string(edge_id);
      edge.kind = edge_kind(xml(), edge_node, std::string(edge_id));
      const std::size_t edge_number = edges_.size();
      if (!edge_by_id_.emplace(edge_id, edge_number).second)
        xml().fail(edge_node, fmt::format("edge {}: duplicate edge id", edge_id));
      if (edge.kind == EdgeKind::internal) {
        const auto junction = signalised_junctions_.find(junction_of_internal_edge(edge_id));
        edge.has_traffic_control = junction != signalised_junctions_.end() && junction->second;
      }
      edge.first_lane = lanes_by_index_.size();
      for (const pugi::xml_node lane_node : edge_node.children("lane")) {
        SumoLane lane;
        const std::string_view lane_id = xml().required(lane_node, "id", edge_context);
        lane.id = std::string(lane_id);
        lane.edge = edge_number;
        lane.index = xml().integer(lane_node, "index", "lane " + lane.id);
        lane.kept = edge.kind != EdgeKind::dropped && passenger_cars_allowed(xml(), lane_node);
        if (lane.kept) {  // geometry of lanes we drop is never used, so it is not checked either
          lane.shape = parse_shape(xml(), lane_node, lane.id, max_lane_points);
          if (lane_node.attribute("width")) {
            lane.width_m = xml().finite_double(lane_node, "width", "lane " + lane.id);
            if (!(lane.width_m > 0)) xml().fail(lane_node, fmt::format("lane {}: width must be positive", lane.id));
          }
          if (edge.kind == EdgeKind::normal && distinct_points(lane.shape) < 2)
            xml().fail(lane_node, fmt::format("lane {}: shape needs two distinct points", lane.id));
        }
        const std::size_t lane_number = lanes_.size();
        if (!lane_by_id_.emplace(lane_id, lane_number).second)
          xml().fail(lane_node, fmt::format("lane {}: duplicate lane id", lane.id));
        // Insertion by index attribute (SUMO writes lanes in index order, so this is nearly always an append).
        const auto edge_lanes = lanes_by_index_.begin() + static_cast<std::ptrdiff_t>(edge.first_lane);
        const auto at =
            std::lower_bound(edge_lanes, lanes_by_index_.end(), lane.index,
                             [&](std::size_t other, std::int64_t index) { return lanes_[other].index < index; });
        if (at != lanes_by_index_.end() && lanes_[*at].index == lane.index)
          xml().fail(lane_node,
                     fmt::format("lane {}: edge {} already has a lane with index {}", lane.id, edge_id, lane.index));
        lanes_by_index_.insert(at, lane_number);
        lanes_.push_back(std::move(lane));
      }
      edge.lane_count = lanes_by_index_.size() - edge.first_lane;
      edges_.push_back(edge);
    }
  }

  // The lanes of an edge, ascending by their index attribute.
  std::span<const std::size_t> lanes_of(const SumoEdge& edge) const {
    return std::span(lanes_by_index_).subspan(edge.first_lane, edge.lane_count);
  }

  // The lane `index` of edge `edge_id`; throws if either does not exist.
  std::size_t lane_of_edge(const pugi::xml_node& connection, std::string_view edge_id, std::int64_t index) const {
    const auto edge_it = edge_by_id_.find(edge_id);
    if (edge_it == edge_by_id_.end()) xml().fail(connection, fmt::format("connection: unknown edge {}", edge_id));
    const auto lanes = lanes_of(edges_[edge_it->second]);
    const auto lane_it = std::lower_bound(lanes.begin(), lanes.end(), index,
                                          [&](std::size_t lane, std::int64_t i) { return lanes_[lane].index < i; });
    if (lane_it == lanes.end() || lanes_[*lane_it].index != index)
      xml().fail(connection, fmt::format("connection: edge {} has no lane {}", edge_id, index));
    return *lane_it;
  }

  void read_connections() {
    for (const pugi::xml_node connection : xml().root().children("connection")) {
      const std::string_view from_edge = xml().required(connection, "from", "connection");
      const std::string_view to_edge = xml().required(connection, "to", "connection");
      const std::size_t from = lane_of_edge(connection, from_edge, xml().integer(connection, "fromLane", "connection"));
      const std::size_t to = lane_of_edge(connection, to_edge, xml().integer(connection, "toLane", "connection"));
      const TurnDirection turn = turn_of_dir(xml(), connection, xml().required(connection, "dir", "connection"));
      std::optional<std::size_t> via;
      if (const auto via_id = xml().optional(connection, "via")) {
        const auto it = lane_by_id_.find(*via_id);
        if (it == lane_by_id_.end()) xml().fail(connection, fmt::format("connection: unknown via lane {}", *via_id));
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

  // The views into the XML text die with it.
  void release_xml() {
    signalised_junctions_ = {};
    edge_by_id_ = {};
    lane_by_id_ = {};
    xml_.reset();
  }

  void add_successor(std::size_t from, std::size_t to) {
    auto& list = lanes_[from].successors;
    if (std::find(list.begin(), list.end(), to) == list.end()) list.push_back(to);
  }

  std::vector<std::string> successor_ids(const SumoLane& lane) const {
    std::vector<std::string> ids;
    std::vector<std::size_t> pending(lane.successors.rbegin(), lane.successors.rend());
    std::unordered_set<std::size_t> expanded;
    while (!pending.empty()) {
      const std::size_t next = pending.back();
      pending.pop_back();
      if (!lanes_[next].bypassed) {
        if (std::find(ids.begin(), ids.end(), lanes_[next].id) == ids.end()) ids.push_back(lanes_[next].id);
      } else if (expanded.insert(next).second) {
        pending.insert(pending.end(), lanes_[next].successors.rbegin(), lanes_[next].successors.rend());
      }
    }
    return ids;
  }

  LaneGraph build(const MapReadOptions& options) {
    // Zero-length internal lanes (junctions without extent) are bypassed: their predecessors lead straight on.
    // Settled for every lane first, since the loop below moves each shape into its spec.
    for (SumoLane& lane : lanes_)
      lane.bypassed = lane.kept && edges_[lane.edge].kind == EdgeKind::internal && distinct_points(lane.shape) < 2;
    LaneGraphBuilder builder;
    for (std::size_t i = 0; i < lanes_.size(); ++i) {
      SumoLane& lane = lanes_[i];
      if (!lane.kept || lane.bypassed) continue;
      const SumoEdge& edge = edges_[lane.edge];
      LaneSpec spec;
      spec.external_id = lane.id;
      spec.width_m = lane.width_m;
      spec.successors = successor_ids(lane);
      if (edge.kind == EdgeKind::internal) {
        spec.in_intersection = true;
        spec.turn = lane.turn_through.value_or(lane.turn_from.value_or(TurnDirection::none));
        spec.has_traffic_control = edge.has_traffic_control;
      }
      // Neighbours: the next kept lane by index on the same edge (SUMO lane 0 is the rightmost). The lanes of an
      // internal edge are the parallel lanes of one link group, and SUMO lets a lane change carry on across them.
      const auto by_index = lanes_of(edge);
      const auto self = std::find(by_index.begin(), by_index.end(), i);
      for (auto it = std::next(self); it != by_index.end(); ++it)
        if (lanes_[*it].kept) {
          spec.left_neighbour = lanes_[*it].id;
          break;
        }
      for (auto it = std::make_reverse_iterator(self); it != by_index.rend(); ++it)
        if (lanes_[*it].kept) {
          spec.right_neighbour = lanes_[*it].id;
          break;
        }
      spec.centerline = std::move(lane.shape);  // no longer read: bypassing was settled above
      builder.add(std::move(spec));
    }
    const std::size_t lanes_in_file = lanes_.size();
    lanes_ = {};  // the graph needs only the specs from here on
    edges_ = {};
    lanes_by_index_ = {};
    if (builder.size() == 0)
      throw InputError(source_, std::nullopt, fmt::format("no lanes for cars among the {} lanes", lanes_in_file));
    return std::move(builder).build(options.build, source_);
  }

  std::string source_;
  std::optional<detail::XmlDocument> xml_;  // only while reading; views below point into its text
  std::unordered_map<std::string_view, bool> signalised_junctions_;  // junction id -> has a traffic light
  std::unordered_map<std::string_view, std::size_t> edge_by_id_;
  std::unordered_map<std::string_view, std::size_t> lane_by_id_;
  std::vector<SumoEdge> edges_;
  std::vector<SumoLane> lanes_;
  std::vector<std::size_t> lanes_by_index_;  // per edge, see SumoEdge
};

}  // namespace

LaneGraph detail::parse_sumo_net_text(std::string text, const std::string& source, const MapReadOptions& options) {
  options.validate();
  return SumoNetReader(std::move(text), source).read(options);
}

LaneGraph parse_sumo_net(std::string_view text, const std::string& source, const MapReadOptions& options) {
  return detail::parse_sumo_net_text(std::string(text), source, options);
}

LaneGraph read_sumo_net(const std::filesystem::path& path, const MapReadOptions& options) {
  detail::check_map_head(path);
  return detail::parse_sumo_net_text(read_file(path), path.string(), options);
}

}  // namespace actseq::map
