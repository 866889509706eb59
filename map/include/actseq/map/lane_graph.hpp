// The lane graph: immutable lanes with topology and geometry, shared by the SUMO and Argoverse paths.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "actseq/core/strong_type.hpp"
#include "actseq/map/geometry.hpp"

namespace actseq::map {

// Dense index of a lane inside one LaneGraph (0..size-1). Never an external id.
using LaneIndex = StrongIndex<struct LaneIndexTag>;

enum class TurnDirection { none, left, right, uturn };
enum class Relation { none, same, successor, predecessor, left_neighbour, right_neighbour };

std::string_view to_string(TurnDirection turn);
std::string_view to_string(Relation relation);

struct Lane {
  LaneIndex index;
  std::string external_id;                  // SUMO lane id or Argoverse lane id, as in the source
  std::vector<geometry::Point> centerline;  // >= 2 distinct points, direction of travel
  std::vector<double> arc_length_m;         // cumulative, same size as centerline
  geometry::BoundingBox bounds;
  double width_m = 3.5;
  TurnDirection turn = TurnDirection::none;
  // The map derived `turn` from the centerline's shape (Argoverse 2 has no turn attribute) rather than declaring it
  // (SUMO's connection dir, Argoverse 1's turn_direction). A derived turn lane's straight head or tail is part of the
  // drawn lane, not of the turn, which the labeler's short-run rule (actions.turn_short_run_min_share) relies on.
  bool turn_from_shape = false;
  bool in_intersection = false;
  bool has_traffic_control = false;
  std::vector<LaneIndex> successors;
  std::vector<LaneIndex> predecessors;
  std::optional<LaneIndex> left_neighbour;   // same direction of travel
  std::optional<LaneIndex> right_neighbour;  // same direction of travel

  double length_m() const { return arc_length_m.back(); }
};

// What a reader hands to the builder: topology by external id.
struct LaneSpec {
  std::string external_id;
  std::vector<geometry::Point> centerline;
  double width_m = 3.5;
  TurnDirection turn = TurnDirection::none;
  bool turn_from_shape = false;  // see Lane::turn_from_shape
  bool in_intersection = false;
  bool has_traffic_control = false;
  std::vector<std::string> successors;
  std::vector<std::string> predecessors;
  std::optional<std::string> left_neighbour;
  std::optional<std::string> right_neighbour;
};

// What to do with a reference to an id that is not in the map.
enum class UnknownReferences {
  error,              // Argoverse 1, SUMO: a broken file
  drop_with_warning,  // Argoverse 2 log maps are crops: ids outside the crop are normal
};

struct BuildOptions {
  UnknownReferences unknown_references = UnknownReferences::error;
  double index_cell_m = 5.0;  // spatial index cell size
  // Each cell also lists the lanes within this distance of it, so a query up to this radius reads one cell. 7 m is the
  // labeler's query (the paper's 5 m candidate radius + a 2 m margin for reuse across steps).
  double index_pad_m = 7.0;
  // Most centerline points one lane may have. Projecting a point onto a lane walks all its points, and the labeler
  // projects every step onto every candidate lane, so one huge lane made `label` grow without bound (1M points: 11 s).
  // Real lanes stay far below: Argoverse 1 ways have ~10 nodes, Argoverse 2 boundaries tens (resampled to 10), SUMO
  // lane shapes at most a few hundred even on long imported roads. A lane beyond it is refused, naming it (exit 3).
  std::size_t max_lane_points = 10'000;
};

class LaneGraph;

// Collects LaneSpecs, then resolves ids and builds the immutable graph. All problems are reported together.
class LaneGraphBuilder {
 public:
  void add(LaneSpec spec);
  std::size_t size() const { return specs_.size(); }
  // Throws InputError / MissingIdError / GeometryError listing every fatal problem. `source` names the file.
  LaneGraph build(const BuildOptions& options = {}, const std::string& source = "lane graph") &&;

 private:
  std::vector<LaneSpec> specs_;
};

// Grid of lane pieces for radius queries (built once with the graph). Cells are padded: each lists every piece of
// lane within pad_m of it, so the common query (radius <= pad) reads one contiguous cell instead of a 3x3 block. A
// piece costs 5 bytes (it names its segments) and every vertex is stored once, so memory grows with the lanes' length,
// not with their vertices times the cells they cross.
class LaneSpatialIndex {
 public:
  LaneSpatialIndex() = default;
  LaneSpatialIndex(const std::vector<Lane>& lanes, double cell_m, double pad_m);
  // Appends to `out` (cleared first) every lane whose centerline passes within `radius_m` of p, ascending order.
  void lanes_within(const geometry::Point& p, double radius_m, std::vector<LaneIndex>& out) const;

 private:
  // A centerline vertex; segment s joins vertices_[s] and vertices_[s + 1] (a lane's last vertex starts none).
  struct Vertex {
    double x;
    double y;
    std::uint32_t lane;
  };
  std::int64_t cell_key(std::int64_t cx, std::int64_t cy) const { return cy * columns_ + cx; }
  // Calls visit(cell key) for every cell within pad_m of segment [a, b] (row by row, left to right).
  template <typename Visit>
  void for_each_cell_near(const geometry::Point& a, const geometry::Point& b, Visit&& visit) const;

  double cell_m_ = 5.0;
  double pad_m_ = 0.0;
  geometry::Point origin_ = geometry::Point::Zero();
  std::int64_t columns_ = 0;
  std::int64_t rows_ = 0;
  // CSR layout: the pieces of cell k are [cell_begin_[k], cell_begin_[k+1]). A piece is piece_length_ consecutive
  // segments of one lane from segment piece_first_; a cell lists them in storage order, so one lane's are adjacent.
  std::vector<std::uint32_t> cell_begin_;
  std::vector<std::uint32_t> piece_first_;
  std::vector<std::uint8_t> piece_length_;
  std::vector<Vertex> vertices_;  // every centerline, whole lanes in Z order of their start (see build)
};

class LaneGraph {
 public:
  LaneGraph() = default;

  std::size_t size() const { return lanes_.size(); }
  bool empty() const { return lanes_.empty(); }
  const Lane& lane(LaneIndex i) const { return lanes_.at(i.value()); }
  const std::vector<Lane>& lanes() const { return lanes_; }
  std::optional<LaneIndex> find(std::string_view external_id) const;
  const geometry::BoundingBox& bounds() const { return bounds_; }

  // How b relates to a (a == b gives `same`; successor wins over neighbour if both hold).
  Relation relation(LaneIndex a, LaneIndex b) const;
  geometry::Projection project(LaneIndex lane, const geometry::Point& p) const;
  // Lanes whose centerline passes within radius_m of p, ascending index; `out` is reused to avoid allocation.
  void lanes_within(const geometry::Point& p, double radius_m, std::vector<LaneIndex>& out) const;
  std::vector<LaneIndex> lanes_within(const geometry::Point& p, double radius_m) const;

  // Non-fatal problems of the built graph: asymmetric or opposite-direction neighbours, neighbours that are also
  // successors, self loops, successors that start far (> 3 m) from the lane's end, and the references dropped
  // during the build. One line each, naming lane ids. (Lanes without successors are normal at a map's edge.)
  std::vector<std::string> validate() const;
  const std::vector<std::string>& build_warnings() const { return build_warnings_; }

 private:
  friend class LaneGraphBuilder;
  std::vector<Lane> lanes_;
  std::unordered_map<std::string, LaneIndex> by_external_id_;
  geometry::BoundingBox bounds_;
  LaneSpatialIndex index_;
  std::vector<std::string> build_warnings_;
};

}  // namespace actseq::map
