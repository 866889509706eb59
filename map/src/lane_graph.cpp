#include "actseq/map/lane_graph.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "actseq/core/error.hpp"

namespace actseq::map {

std::string_view to_string(TurnDirection turn) {
  switch (turn) {
    case TurnDirection::none:
      return "none";
    case TurnDirection::left:
      return "left";
    case TurnDirection::right:
      return "right";
    case TurnDirection::uturn:
      return "uturn";
  }
  return "?";
}

std::string_view to_string(Relation relation) {
  switch (relation) {
    case Relation::none:
      return "none";
    case Relation::same:
      return "same";
    case Relation::successor:
      return "successor";
    case Relation::predecessor:
      return "predecessor";
    case Relation::left_neighbour:
      return "left_neighbour";
    case Relation::right_neighbour:
      return "right_neighbour";
  }
  return "?";
}

void LaneGraphBuilder::add(LaneSpec spec) { specs_.push_back(std::move(spec)); }

namespace {

// Drops repeated consecutive vertices (each compared with the last one kept), in place; a lane of one distinct point
// is degenerate.
std::vector<geometry::Point> without_repeated_points(std::vector<geometry::Point> line) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < line.size(); ++i)
    if (kept == 0 || (line[i] - line[kept - 1]).squaredNorm() > 1e-12) line[kept++] = line[i];
  line.resize(kept);
  return line;
}

void append_unique(std::vector<LaneIndex>& v, LaneIndex i) {
  if (std::find(v.begin(), v.end(), i) == v.end()) v.push_back(i);
}

}  // namespace

LaneGraph LaneGraphBuilder::build(const BuildOptions& options, const std::string& source) && {
  if (!(options.index_cell_m > 0)) throw ConfigError("index cell size must be positive");
  if (!(options.index_pad_m >= 0 && options.index_pad_m < 1000)) throw ConfigError("index pad must be in [0, 1000) m");
  if (options.max_lane_points < 2) throw ConfigError("the most points per lane must be at least 2");
  LaneGraph graph;
  std::vector<std::string> problems;
  graph.lanes_.reserve(specs_.size());
  graph.by_external_id_.reserve(specs_.size());

  for (auto& spec : specs_) {
    if (spec.external_id.empty()) {
      problems.push_back(fmt::format("lane #{} has an empty id", graph.lanes_.size()));
      continue;
    }
    const LaneIndex index(static_cast<std::uint32_t>(graph.lanes_.size()));
    if (!graph.by_external_id_.emplace(spec.external_id, index).second) {
      problems.push_back(fmt::format("lane {}: duplicate id", spec.external_id));
      continue;
    }
    Lane lane;
    lane.index = index;
    if (spec.centerline.size() > options.max_lane_points)  // readers refuse it earlier, with the line
      problems.push_back(fmt::format("lane {}: {} centerline points, more than the {} a lane may have",
                                     spec.external_id, spec.centerline.size(), options.max_lane_points));
    lane.external_id = spec.external_id;
    const bool finite = std::all_of(spec.centerline.begin(), spec.centerline.end(),
                                    [](const geometry::Point& p) { return p.allFinite(); });
    if (!finite) problems.push_back(fmt::format("lane {}: non-finite centerline coordinate", spec.external_id));
    // Map frames (UTM, city frames) stay within a few thousand km; beyond this a file is broken (found by fuzzing).
    constexpr double max_coordinate_m = 1e9;
    const auto far = std::find_if(spec.centerline.begin(), spec.centerline.end(), [](const geometry::Point& p) {
      return p.allFinite() && p.cwiseAbs().maxCoeff() > max_coordinate_m;
    });
    if (far != spec.centerline.end())
      problems.push_back(fmt::format("lane {}: coordinate ({}, {}) is more than 1e9 m from the origin",
                                     spec.external_id, far->x(), far->y()));
    lane.centerline = without_repeated_points(std::move(spec.centerline));  // the spec's geometry is not used again
    if (finite && lane.centerline.size() < 2)
      problems.push_back(fmt::format("lane {}: degenerate centerline ({} distinct point{})", spec.external_id,
                                     lane.centerline.size(), lane.centerline.size() == 1 ? "" : "s"));
    lane.arc_length_m = geometry::cumulative_arc_length(lane.centerline);
    for (const auto& p : lane.centerline) lane.bounds.extend(p);
    if (!(std::isfinite(spec.width_m) && spec.width_m > 0))
      problems.push_back(fmt::format("lane {}: invalid width {}", spec.external_id, spec.width_m));
    lane.width_m = spec.width_m;
    lane.turn = spec.turn;
    lane.turn_from_shape = spec.turn_from_shape;
    lane.in_intersection = spec.in_intersection;
    lane.has_traffic_control = spec.has_traffic_control;
    graph.lanes_.push_back(std::move(lane));
  }

  // Resolve references by external id.
  const auto resolve = [&](const std::string& from, const std::string& id,
                           const char* what) -> std::optional<LaneIndex> {
    const auto it = graph.by_external_id_.find(id);
    if (it != graph.by_external_id_.end()) return it->second;
    const std::string message = fmt::format("lane {}: unknown {} id {}", from, what, id);
    if (options.unknown_references == UnknownReferences::error)
      problems.push_back(message);
    else
      graph.build_warnings_.push_back(message);
    return std::nullopt;
  };
  for (const auto& spec : specs_) {
    const auto self_it = graph.by_external_id_.find(spec.external_id);
    if (spec.external_id.empty() || self_it == graph.by_external_id_.end()) continue;
    Lane& lane = graph.lanes_[self_it->second.value()];
    if (lane.external_id != spec.external_id) continue;  // a duplicate spec: already reported
    for (const auto& id : spec.successors)
      if (auto j = resolve(spec.external_id, id, "successor")) append_unique(lane.successors, *j);
    for (const auto& id : spec.predecessors)
      if (auto j = resolve(spec.external_id, id, "predecessor")) append_unique(lane.predecessors, *j);
    if (spec.left_neighbour) lane.left_neighbour = resolve(spec.external_id, *spec.left_neighbour, "left neighbour");
    if (spec.right_neighbour)
      lane.right_neighbour = resolve(spec.external_id, *spec.right_neighbour, "right neighbour");
  }
  if (!problems.empty()) throw InputError(source, std::nullopt, "invalid lane graph: " + join_problems(problems));
  std::vector<LaneSpec>().swap(specs_);  // the specs are spent: free them before the spatial index takes its memory

  // Successor and predecessor lists are made symmetric: sources often give only one direction.
  for (auto& lane : graph.lanes_) {
    for (LaneIndex s : lane.successors) append_unique(graph.lanes_[s.value()].predecessors, lane.index);
    for (LaneIndex p : lane.predecessors) append_unique(graph.lanes_[p.value()].successors, lane.index);
  }
  for (const auto& lane : graph.lanes_) graph.bounds_.extend(lane.bounds);
  graph.index_ = LaneSpatialIndex(graph.lanes_, options.index_cell_m, options.index_pad_m);
  return graph;
}

std::optional<LaneIndex> LaneGraph::find(std::string_view external_id) const {
  const auto it = by_external_id_.find(std::string(external_id));
  if (it == by_external_id_.end()) return std::nullopt;
  return it->second;
}

Relation LaneGraph::relation(LaneIndex a, LaneIndex b) const {
  if (a == b) return Relation::same;
  const Lane& la = lane(a);
  if (std::find(la.successors.begin(), la.successors.end(), b) != la.successors.end()) return Relation::successor;
  if (std::find(la.predecessors.begin(), la.predecessors.end(), b) != la.predecessors.end())
    return Relation::predecessor;
  if (la.left_neighbour == b) return Relation::left_neighbour;
  if (la.right_neighbour == b) return Relation::right_neighbour;
  return Relation::none;
}

geometry::Projection LaneGraph::project(LaneIndex i, const geometry::Point& p) const {
  const Lane& l = lane(i);
  return geometry::project_onto_polyline(l.centerline, l.arc_length_m, p);
}

void LaneGraph::lanes_within(const geometry::Point& p, double radius_m, std::vector<LaneIndex>& out) const {
  index_.lanes_within(p, radius_m, out);
}

std::vector<LaneIndex> LaneGraph::lanes_within(const geometry::Point& p, double radius_m) const {
  std::vector<LaneIndex> out;
  lanes_within(p, radius_m, out);
  return out;
}

std::vector<std::string> LaneGraph::validate() const {
  std::vector<std::string> problems = build_warnings_;
  const auto mean_direction = [](const Lane& l) { return (l.centerline.back() - l.centerline.front()).normalized(); };
  for (const Lane& l : lanes_) {
    const auto check_neighbour = [&](const std::optional<LaneIndex>& n, bool left) {
      if (!n) return;
      const char* side = left ? "left" : "right";
      if (*n == l.index) {
        problems.push_back(fmt::format("lane {}: is its own {} neighbour", l.external_id, side));
        return;
      }
      const Lane& other = lane(*n);
      const auto& back = left ? other.right_neighbour : other.left_neighbour;
      if (back != l.index)
        problems.push_back(fmt::format("lane {}: {} neighbour {} does not name it as its {} neighbour", l.external_id,
                                       side, other.external_id, left ? "right" : "left"));
      if (mean_direction(l).dot(mean_direction(other)) < 0)
        problems.push_back(
            fmt::format("lane {}: {} neighbour {} runs the opposite way", l.external_id, side, other.external_id));
      if (relation(l.index, *n) == Relation::successor || relation(l.index, *n) == Relation::predecessor)
        problems.push_back(fmt::format("lane {}: {} neighbour {} is also a successor or predecessor", l.external_id,
                                       side, other.external_id));
    };
    check_neighbour(l.left_neighbour, true);
    check_neighbour(l.right_neighbour, false);
    for (LaneIndex s : l.successors) {
      const double gap = (lane(s).centerline.front() - l.centerline.back()).norm();
      if (gap > 3.0)
        problems.push_back(
            fmt::format("lane {}: successor {} starts {:.1f} m from its end", l.external_id, lane(s).external_id, gap));
    }
    if (std::find(l.successors.begin(), l.successors.end(), l.index) != l.successors.end())
      problems.push_back(fmt::format("lane {}: is its own successor", l.external_id));
  }
  return problems;
}

}  // namespace actseq::map
