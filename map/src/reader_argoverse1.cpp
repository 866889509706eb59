// Argoverse 1 vector-map XML (<ArgoverseVectorMap> of <node> and <way>) -> LaneGraph.
#include <fmt/format.h>

#include <unordered_map>
#include <unordered_set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/map/readers.hpp"
#include "reader_common.hpp"

namespace actseq::map {

namespace {

// A lane id reference inside a way, kept with its element so an unknown id can be reported by line.
struct Reference {
  std::int64_t id;
  pugi::xml_node tag;
  const char* what;
};

class Argoverse1Reader {
 public:
  Argoverse1Reader(std::string_view text, const std::string& source) : xml_(text, source) {
    xml_.require_root("ArgoverseVectorMap", "Argoverse 1 vector map");
  }

  LaneGraph read(const MapReadOptions& options) {
    read_nodes();
    for (const pugi::xml_node way : xml_.root().children("way")) read_way(way, options);
    if (lanes_.empty()) throw InputError(xml_.source(), std::nullopt, "no <way> lanes in the map");
    if (options.build.unknown_references == UnknownReferences::error) check_references();
    LaneGraphBuilder builder;
    for (LaneSpec& spec : lanes_) builder.add(std::move(spec));
    return std::move(builder).build(options.build, xml_.source());
  }

 private:
  void read_nodes() {
    for (const pugi::xml_node node : xml_.root().children("node")) {
      const std::int64_t id = xml_.integer(node, "id", "node");
      const std::string context = fmt::format("node {}", id);
      const geometry::Point p(xml_.finite_double(node, "x", context), xml_.finite_double(node, "y", context));
      if (!nodes_.emplace(id, p).second) xml_.fail(node, context + ": duplicate node id");
    }
  }

  bool boolean(const pugi::xml_node& tag, std::string_view value, const std::string& context) const {
    if (value == "True") return true;
    if (value == "False") return false;
    xml_.fail(tag, fmt::format("{}: {}=\"{}\" is neither True nor False", context, tag.attribute("k").value(), value));
  }

  std::int64_t lane_id(const pugi::xml_node& tag, std::string_view value, const std::string& context) const {
    const auto id = parse_int(value);
    if (!id) xml_.fail(tag, fmt::format("{}: {}=\"{}\" is not a lane id", context, tag.attribute("k").value(), value));
    return *id;
  }

  void read_way(const pugi::xml_node& way, const MapReadOptions& options) {
    const std::int64_t id = xml_.integer(way, "lane_id", "way");
    const std::string context = fmt::format("way {}", id);
    if (!way_ids_.insert(id).second) xml_.fail(way, context + ": duplicate lane id");
    LaneSpec spec;
    spec.external_id = std::to_string(id);
    spec.width_m = options.default_width_m;  // Argoverse 1 has no lane widths
    std::unordered_set<std::string> single_tags_seen;
    for (const pugi::xml_node child : way.children()) {
      if (std::string_view(child.name()) == "nd") {
        if (spec.centerline.size() == options.build.max_lane_points)  // BuildOptions::max_lane_points says why
          xml_.fail(child, fmt::format("{}: more than the {} centerline nodes a lane may have", context,
                                       options.build.max_lane_points));
        const std::int64_t ref = xml_.integer(child, "ref", context);
        const auto it = nodes_.find(ref);
        if (it == nodes_.end()) xml_.fail(child, fmt::format("{}: unknown node {}", context, ref));
        spec.centerline.push_back(it->second);
        continue;
      }
      if (std::string_view(child.name()) != "tag") continue;
      const std::string key(xml_.required(child, "k", context));
      const std::string_view value = xml_.required(child, "v", context);
      if (key == "predecessor" || key == "successor") {
        const std::int64_t other = lane_id(child, value, context);
        (key == "successor" ? spec.successors : spec.predecessors).push_back(std::to_string(other));
        references_.push_back({other, child, key == "successor" ? "successor" : "predecessor"});
        continue;
      }
      const bool known = key == "has_traffic_control" || key == "turn_direction" || key == "is_intersection" ||
                         key == "l_neighbor_id" || key == "r_neighbor_id";
      if (!known) continue;  // other tags carry nothing the lane graph uses
      if (!single_tags_seen.insert(key).second) xml_.fail(child, fmt::format("{}: repeated tag {}", context, key));
      if (key == "has_traffic_control") {
        spec.has_traffic_control = boolean(child, value, context);
      } else if (key == "is_intersection") {
        spec.in_intersection = boolean(child, value, context);
      } else if (key == "turn_direction") {
        if (value == "LEFT")
          spec.turn = TurnDirection::left;
        else if (value == "RIGHT")
          spec.turn = TurnDirection::right;
        else if (value == "NONE")
          spec.turn = TurnDirection::none;
        else
          xml_.fail(child, fmt::format("{}: turn_direction \"{}\" is not LEFT, RIGHT or NONE", context, value));
      } else if (value != "None") {
        const std::int64_t other = lane_id(child, value, context);
        const bool left = key == "l_neighbor_id";
        (left ? spec.left_neighbour : spec.right_neighbour) = std::to_string(other);
        references_.push_back({other, child, left ? "left neighbour" : "right neighbour"});
      }
    }
    if (spec.centerline.size() < 2) xml_.fail(way, context + ": centerline needs at least two <nd> nodes");
    lanes_.push_back(std::move(spec));
  }

  // Reported here (not by the builder) so the message can give the line of the reference.
  void check_references() const {
    for (const Reference& ref : references_)
      if (!way_ids_.contains(ref.id))
        xml_.fail(ref.tag, fmt::format("way {}: unknown {} lane id {}", ref.tag.parent().attribute("lane_id").value(),
                                       ref.what, ref.id));
  }

  detail::XmlDocument xml_;
  std::unordered_map<std::int64_t, geometry::Point> nodes_;
  std::unordered_set<std::int64_t> way_ids_;
  std::vector<LaneSpec> lanes_;
  std::vector<Reference> references_;
};

}  // namespace

LaneGraph parse_argoverse1_xml(std::string_view text, const std::string& source, const MapReadOptions& options) {
  options.validate();
  return Argoverse1Reader(text, source).read(options);
}

LaneGraph read_argoverse1_xml(const std::filesystem::path& path, const MapReadOptions& options) {
  detail::check_map_head(path);
  return parse_argoverse1_xml(read_file(path), path.string(), options);
}

}  // namespace actseq::map
