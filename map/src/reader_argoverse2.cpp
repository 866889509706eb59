// Argoverse 2 log-map JSON (lane_segments with left/right boundaries) -> LaneGraph; ids outside the crop warn.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <unordered_map>
#include <unordered_set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/json_sax.hpp"
#include "actseq/map/readers.hpp"
#include "reader_common.hpp"

namespace actseq::map {

namespace {

using nlohmann::json;

class Argoverse2Reader {
 public:
  Argoverse2Reader(std::string_view text, std::string source) : source_(std::move(source)) { parse(text); }

  LaneGraph read(const MapReadOptions& options) {
    const json* segments = find_member(document_, "lane_segments");
    if (!segments) fail("top level: no \"lane_segments\" (not an Argoverse 2 log map)");
    if (!segments->is_object()) fail("\"lane_segments\" is not an object");

    // First pass: which segments are kept, so references to dropped ones can be skipped.
    std::vector<std::pair<std::string, const json*>> kept;
    std::unordered_set<std::int64_t> seen_ids;
    for (const auto& [key, segment] : segments->items()) {
      const std::string context = fmt::format("lane_segments[\"{}\"]", key);
      if (!segment.is_object()) fail(context + ": not an object");
      const std::int64_t id = integer(segment, "id", context);
      if (!seen_ids.insert(id).second) fail(fmt::format("{}: duplicate lane id {}", context, id));
      const std::string& lane_type = string(segment, "lane_type", context);
      // Cars drive on VEHICLE and BUS lanes; BIKE and PEDESTRIAN lanes are not part of the vehicle graph.
      if (lane_type == "VEHICLE" || lane_type == "BUS")
        kept.emplace_back(context, &segment);
      else
        dropped_.insert(id);
    }

    if (kept.empty()) fail(fmt::format("no VEHICLE or BUS lanes among the {} lane segments", segments->size()));
    std::vector<LaneSpec> specs;
    specs.reserve(kept.size());
    for (const auto& [context, segment] : kept) specs.push_back(lane_spec(*segment, context, options));
    drop_opposite_neighbours(specs);
    derive_turns_over_chains(specs, options);

    LaneGraphBuilder builder;
    for (LaneSpec& spec : specs) builder.add(std::move(spec));
    BuildOptions build = options.build;
    build.unknown_references = UnknownReferences::drop_with_warning;  // log maps are crops
    return std::move(builder).build(build, source_);
  }

 private:
  void parse(std::string_view text) {
    // Duplicate keys in lane_segments would silently overwrite each other: the keys directly under it are watched
    // while the document is built. (nlohmann's parser_callback_t does the same but is ~40x slower on a 38 MB map.)
    bool in_segments = false;
    std::unordered_set<std::string> segment_keys;
    std::string duplicate_segment_key;
    const auto watch = [&](const JsonKey& key) {
      if (key.depth == 1) {
        in_segments = key.name == "lane_segments";
      } else if (key.depth == 2 && in_segments && !segment_keys.emplace(key.name).second &&
                 duplicate_segment_key.empty()) {
        duplicate_segment_key = key.name;
      }
    };
    try {
      document_ = parse_json_watching_keys(text, watch);
    } catch (const json::parse_error& e) {
      throw InputError(source_, detail::LineIndex(text).line_of(static_cast<std::ptrdiff_t>(e.byte) - 1),
                       std::string("invalid JSON: ") + e.what());
    } catch (const json::out_of_range& e) {  // a number too large for a double: the exception has no position
      throw InputError(source_, detail::LineIndex(text).line_of(json_error_offset(text)),
                       std::string("invalid JSON: ") + e.what());
    }
    if (!document_.is_object()) fail("top level is not a JSON object");
    if (!duplicate_segment_key.empty()) fail(fmt::format("lane_segments: duplicate lane id {}", duplicate_segment_key));
  }

  [[noreturn]] void fail(const std::string& what) const { throw InputError(source_, std::nullopt, what); }

  static const json* find_member(const json& object, const char* key) {
    const auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
  }
  const json& member(const json& object, const char* key, const std::string& context) const {
    const json* value = find_member(object, key);
    if (!value) fail(fmt::format("{}: missing \"{}\"", context, key));
    return *value;
  }
  std::int64_t integer(const json& object, const char* key, const std::string& context) const {
    const json& value = member(object, key, context);
    if (!value.is_number_integer()) fail(fmt::format("{}.{}: {} is not an integer id", context, key, value.dump()));
    return value.get<std::int64_t>();
  }
  const std::string& string(const json& object, const char* key, const std::string& context) const {
    const json& value = member(object, key, context);
    if (!value.is_string()) fail(fmt::format("{}.{}: {} is not a string", context, key, value.dump()));
    return value.get_ref<const std::string&>();
  }
  bool boolean(const json& object, const char* key, const std::string& context) const {
    const json& value = member(object, key, context);
    if (!value.is_boolean()) fail(fmt::format("{}.{}: {} is not true or false", context, key, value.dump()));
    return value.get<bool>();
  }
  double finite(const json& object, const char* key, const std::string& context) const {
    const json& value = member(object, key, context);
    if (!value.is_number() || !std::isfinite(value.get<double>()))
      fail(fmt::format("{}.{}: {} is not a finite number", context, key, value.dump()));
    return value.get<double>();
  }

  std::vector<geometry::Point> boundary(const json& segment, const char* key, const std::string& context,
                                        std::size_t max_points) const {
    const json& points = member(segment, key, context);
    if (!points.is_array()) fail(fmt::format("{}.{}: not an array of points", context, key));
    if (points.size() > max_points)  // BuildOptions::max_lane_points says why
      fail(fmt::format("{}.{}: {} points, more than the {} a lane boundary may have", context, key, points.size(),
                       max_points));
    std::vector<geometry::Point> line;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::string point_context = fmt::format("{}.{}[{}]", context, key, i);
      if (!points[i].is_object()) fail(point_context + ": not a point object");
      line.emplace_back(finite(points[i], "x", point_context), finite(points[i], "y", point_context));
    }
    if (geometry::polyline_length(line) <= 0) fail(fmt::format("{}.{}: needs two distinct points", context, key));
    return line;
  }

  // Lane references to dropped (e.g. BIKE) lanes are skipped; ids not in the file go to the builder, which warns.
  std::vector<std::string> references(const json& segment, const char* key, const std::string& context) const {
    const json& ids = member(segment, key, context);
    if (!ids.is_array()) fail(fmt::format("{}.{}: not an array of lane ids", context, key));
    std::vector<std::string> out;
    for (const json& id : ids) {
      if (!id.is_number_integer()) fail(fmt::format("{}.{}: {} is not an integer id", context, key, id.dump()));
      if (!dropped_.contains(id.get<std::int64_t>())) out.push_back(std::to_string(id.get<std::int64_t>()));
    }
    return out;
  }
  std::optional<std::string> neighbour(const json& segment, const char* key, const std::string& context) const {
    const json* id = find_member(segment, key);
    if (!id || id->is_null()) return std::nullopt;
    if (!id->is_number_integer()) fail(fmt::format("{}.{}: {} is not an integer id or null", context, key, id->dump()));
    if (dropped_.contains(id->get<std::int64_t>())) return std::nullopt;
    return std::to_string(id->get<std::int64_t>());
  }

  LaneSpec lane_spec(const json& segment, const std::string& context, const MapReadOptions& options) const {
    LaneSpec spec;
    spec.external_id = std::to_string(integer(segment, "id", context));
    const std::size_t max_points = options.build.max_lane_points;
    const auto left =
        geometry::resample(boundary(segment, "left_lane_boundary", context, max_points), options.av2_centerline_points);
    const auto right = geometry::resample(boundary(segment, "right_lane_boundary", context, max_points),
                                          options.av2_centerline_points);
    double width_sum = 0;
    for (std::size_t k = 0; k < left.size(); ++k) {
      spec.centerline.push_back((left[k] + right[k]) / 2);
      width_sum += (left[k] - right[k]).norm();
    }
    spec.width_m = width_sum / static_cast<double>(left.size());
    if (!(spec.width_m > 0)) fail(context + ": left and right boundaries coincide (zero width)");
    if (geometry::polyline_length(spec.centerline) <= 0) fail(context + ": centerline has zero length");
    spec.in_intersection = boolean(segment, "is_intersection", context);
    if (spec.in_intersection) spec.turn = derive_turn(spec.centerline, options);
    spec.turn_from_shape = spec.in_intersection;  // AV2 declares no turns: every junction lane's is read from its shape
    spec.successors = references(segment, "successors", context);
    spec.predecessors = references(segment, "predecessors", context);
    spec.left_neighbour = neighbour(segment, "left_neighbor_id", context);
    spec.right_neighbour = neighbour(segment, "right_neighbor_id", context);
    return spec;
  }

  static TurnDirection derive_turn(const std::vector<geometry::Point>& centerline, const MapReadOptions& options) {
    const double change_deg = geometry::total_heading_change(centerline) * 180.0 / std::numbers::pi;
    if (std::abs(change_deg) > options.av2_uturn_threshold_deg) return TurnDirection::uturn;
    if (change_deg > options.av2_turn_threshold_deg) return TurnDirection::left;
    if (change_deg < -options.av2_turn_threshold_deg) return TurnDirection::right;
    return TurnDirection::none;
  }

  // Issue 9, class 4: AV2 sometimes draws a turn as a slightly curved junction lane and a strongly curved connector
  // before or after it; the junction lane alone reads "straight" and the turn is lost. A junction lane that its own
  // change leaves without a turn is judged over its chain (MapReadOptions::av2_chain_*): the connectors count only
  // where nothing else could share them (single links both ways, no neighbours: on a road with neighbours a bend is
  // the road's), where they are short, and where they curve the way the junction lane already does (a connector
  // curving back is a lane straightening out, not more turn). Runs after drop_opposite_neighbours (AV2 links lanes
  // across the centre line as neighbours; those are no neighbours here).
  static void derive_turns_over_chains(std::vector<LaneSpec>& specs, const MapReadOptions& options) {
    if (options.av2_chain_max_connector_length_m <= 0) return;
    std::unordered_map<std::string, const LaneSpec*> by_id;
    for (const LaneSpec& spec : specs) by_id.emplace(spec.external_id, &spec);
    constexpr double deg_per_rad = 180.0 / std::numbers::pi;
    const auto own_deg = [&](const LaneSpec& s) { return geometry::total_heading_change(s.centerline) * deg_per_rad; };
    const auto first_heading = [](const LaneSpec& s) { return geometry::heading(s.centerline[0], s.centerline[1]); };
    const auto last_heading = [](const LaneSpec& s) {
      return geometry::heading(s.centerline[s.centerline.size() - 2], s.centerline.back());
    };
    // The only lane linked from `spec` that way, if it links back to `spec` only and may be part of a chain.
    const auto connector = [&](const LaneSpec& spec, const std::vector<std::string>& links,
                               bool after) -> const LaneSpec* {
      if (links.size() != 1) return nullptr;
      const auto it = by_id.find(links.front());
      if (it == by_id.end() || it->second == &spec) return nullptr;
      const LaneSpec& other = *it->second;
      const auto& back_links = after ? other.predecessors : other.successors;
      if (back_links.size() != 1 || back_links.front() != spec.external_id) return nullptr;
      if (other.left_neighbour || other.right_neighbour) return nullptr;
      if (geometry::polyline_length(other.centerline) > options.av2_chain_max_connector_length_m) return nullptr;
      return &other;
    };
    for (LaneSpec& spec : specs) {
      if (!spec.in_intersection || spec.turn != TurnDirection::none) continue;
      const double own = own_deg(spec);
      if (std::abs(own) < options.av2_chain_min_own_deg) continue;
      const double side = own > 0 ? 1.0 : -1.0;
      double chain_deg = own;
      if (const LaneSpec* after = connector(spec, spec.successors, true); after && side * own_deg(*after) > 0)
        chain_deg += own_deg(*after) + geometry::wrap_angle(first_heading(*after) - last_heading(spec)) * deg_per_rad;
      if (const LaneSpec* before = connector(spec, spec.predecessors, false); before && side * own_deg(*before) > 0)
        chain_deg += own_deg(*before) + geometry::wrap_angle(first_heading(spec) - last_heading(*before)) * deg_per_rad;
      // (A chain never reads a turn it set: connectors count by their geometry, so the order of lanes is no matter.)
      if (side * chain_deg > options.av2_turn_threshold_deg)
        spec.turn = side > 0 ? TurnDirection::left : TurnDirection::right;
    }
  }

  // AV2 also links lanes across the centre line as neighbours; a LaneGraph neighbour runs the same way.
  static void drop_opposite_neighbours(std::vector<LaneSpec>& specs) {
    std::unordered_map<std::string, const LaneSpec*> by_id;
    for (const LaneSpec& spec : specs) by_id.emplace(spec.external_id, &spec);
    const auto direction = [](const LaneSpec& s) {
      return geometry::Point(s.centerline.back() - s.centerline.front());
    };
    std::vector<std::pair<LaneSpec*, bool>> to_clear;  // (lane, left side)
    for (LaneSpec& spec : specs) {
      for (const bool left : {true, false}) {
        const auto& id = left ? spec.left_neighbour : spec.right_neighbour;
        if (!id) continue;
        const auto it = by_id.find(*id);
        if (it != by_id.end() && direction(spec).dot(direction(*it->second)) < 0) to_clear.emplace_back(&spec, left);
      }
    }
    for (const auto& [spec, left] : to_clear) (left ? spec->left_neighbour : spec->right_neighbour).reset();
  }

  std::string source_;
  json document_;
  std::unordered_set<std::int64_t> dropped_;
};

}  // namespace

LaneGraph parse_argoverse2_json(std::string_view text, const std::string& source, const MapReadOptions& options) {
  options.validate();
  return Argoverse2Reader(text, source).read(options);
}

LaneGraph read_argoverse2_json(const std::filesystem::path& path, const MapReadOptions& options) {
  detail::check_map_head(path);
  return parse_argoverse2_json(read_file(path), path.string(), options);
}

}  // namespace actseq::map
