// The padded grid behind LaneGraph::lanes_within: build (two passes over the segments) and query.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "actseq/core/error.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::map {

namespace {
// Cells at most 64 per segment (at least 2^16, at most 2^24): a small map with a far outlier vertex (a broken file)
// gets big cells instead of a huge, empty grid.
std::int64_t max_cells_for(const std::vector<Lane>& lanes) {
  std::int64_t segments = 0;
  for (const auto& l : lanes) segments += static_cast<std::int64_t>(l.centerline.size()) - 1;
  return std::clamp<std::int64_t>(64 * segments, std::int64_t{1} << 16, std::int64_t{1} << 24);
}

// The part of segment [a, b] with lo <= y <= hi, as parameters [t0, t1] (empty when t0 > t1).
std::pair<double, double> clip_to_band(const geometry::Point& a, const geometry::Point& b, double lo, double hi) {
  const double dy = b.y() - a.y();
  if (dy == 0) return (a.y() >= lo && a.y() <= hi) ? std::pair{0.0, 1.0} : std::pair{1.0, 0.0};
  double t0 = (lo - a.y()) / dy, t1 = (hi - a.y()) / dy;
  if (t0 > t1) std::swap(t0, t1);
  return {std::max(t0, 0.0), std::min(t1, 1.0)};
}

// floor(v / cell) limited to [-1, count] in double before the cast, so a far-away (finite) point cannot overflow it;
// callers clamp to the grid, and -1 / count mark "before the first" / "after the last" cell.
std::int64_t clamped_cell(double v, double cell_m, std::int64_t count) {
  const double c = std::floor(v / cell_m);
  if (!(c >= 0)) return c < 0 ? -1 : 0;
  return c >= static_cast<double>(count) ? count : static_cast<std::int64_t>(c);
}
}  // namespace

template <typename Visit>
void LaneSpatialIndex::for_each_cell_near(const geometry::Point& a, const geometry::Point& b, Visit&& visit) const {
  // A cell holds every segment that comes within pad_m of it (a conservative test: distance to the cell centre <=
  // half diagonal + pad).
  const double reach = cell_m_ * std::sqrt(0.5) + pad_m_;
  const geometry::Point pad(pad_m_, pad_m_);
  const geometry::Point lo = a.cwiseMin(b) - pad - origin_;
  const geometry::Point hi = a.cwiseMax(b) + pad - origin_;
  const auto cy1 = std::min(clamped_cell(hi.y(), cell_m_, rows_), rows_ - 1);
  for (auto cy = std::max<std::int64_t>(clamped_cell(lo.y(), cell_m_, rows_), 0); cy <= cy1; ++cy) {
    // Per row only the columns near the segment's part in the row's band (a long diagonal segment would otherwise
    // visit its whole bounding box).
    const double band_lo = origin_.y() + static_cast<double>(cy) * cell_m_ - reach;
    const auto [t0, t1] = clip_to_band(a, b, band_lo, band_lo + cell_m_ + 2 * reach);
    if (t0 > t1) continue;
    const double x0 = a.x() + t0 * (b.x() - a.x()), x1 = a.x() + t1 * (b.x() - a.x());
    const auto cx0 = std::max<std::int64_t>(clamped_cell(std::min(x0, x1) - reach - origin_.x(), cell_m_, columns_), 0);
    const auto cx1 = std::min(clamped_cell(std::max(x0, x1) + reach - origin_.x(), cell_m_, columns_), columns_ - 1);
    for (auto cx = cx0; cx <= cx1; ++cx) {
      const geometry::Point centre = origin_ + geometry::Point((cx + 0.5) * cell_m_, (cy + 0.5) * cell_m_);
      if (geometry::squared_distance_to_segment(centre, a, b) > reach * reach * 1.0001) continue;
      visit(cell_key(cx, cy));
    }
  }
}

LaneSpatialIndex::LaneSpatialIndex(const std::vector<Lane>& lanes, double cell_m, double pad_m)
    : cell_m_(cell_m), pad_m_(pad_m) {
  geometry::BoundingBox all;
  for (const auto& l : lanes) all.extend(l.bounds);
  if (all.empty()) return;
  // The grid reaches pad_m beyond every lane, so the cell of any point within pad_m of a lane exists.
  origin_ = all.min - geometry::Point(pad_m_, pad_m_);
  const geometry::Point far_corner = all.max + geometry::Point(pad_m_, pad_m_);
  // Cell counts in double until they fit (the builder caps coordinates at 1e9 m, so this ends and the casts are safe).
  const geometry::Point extent = far_corner - origin_;
  const auto max_cells = static_cast<double>(max_cells_for(lanes));
  const auto count = [&](double length_m) { return std::floor(length_m / cell_m_) + 1; };
  while (count(extent.x()) * count(extent.y()) > max_cells) cell_m_ *= 2;
  columns_ = static_cast<std::int64_t>(count(extent.x()));
  rows_ = static_cast<std::int64_t>(count(extent.y()));

  std::size_t vertex_count = 0;
  for (const auto& l : lanes) vertex_count += l.centerline.size();
  if (vertex_count > std::numeric_limits<std::uint32_t>::max())
    throw GeometryError(
        fmt::format("lane graph has {} centerline vertices; the spatial index holds at most 2^32", vertex_count));
  vertices_.reserve(vertex_count);
  for (std::uint32_t li = 0; li < lanes.size(); ++li)
    for (const auto& p : lanes[li].centerline) vertices_.push_back({p.x(), p.y(), li});

  // Pass 1 notes the cells of every segment, in segment order; pass 2 places the segments by cell (a counting sort),
  // so every cell lists its segments in ascending order and the memory is the final index plus one key per entry.
  std::vector<std::uint32_t> keys;
  std::vector<std::uint32_t> keys_per_segment(vertices_.size(), 0);
  for (std::size_t s = 0; s + 1 < vertices_.size(); ++s) {
    if (vertices_[s].lane != vertices_[s + 1].lane) continue;
    const geometry::Point a(vertices_[s].x, vertices_[s].y), b(vertices_[s + 1].x, vertices_[s + 1].y);
    const std::size_t before = keys.size();
    for_each_cell_near(a, b, [&](std::int64_t key) { keys.push_back(static_cast<std::uint32_t>(key)); });
    keys_per_segment[s] = static_cast<std::uint32_t>(keys.size() - before);
  }
  if (keys.size() >= std::numeric_limits<std::uint32_t>::max())
    throw GeometryError(fmt::format("spatial index would need {} cell entries (at most 2^32): cell size {} m, pad {} m",
                                    keys.size(), cell_m_, pad_m_));
  cell_begin_.assign(static_cast<std::size_t>(columns_ * rows_) + 1, 0);
  for (const std::uint32_t key : keys) ++cell_begin_[key + 1];
  for (std::size_t k = 1; k < cell_begin_.size(); ++k) cell_begin_[k] += cell_begin_[k - 1];
  segments_.resize(keys.size());
  // cell_begin_[key] serves as the cell's write cursor, then every cursor sits at the next cell's start: shift back.
  std::size_t next_key = 0;
  for (std::size_t s = 0; s < keys_per_segment.size(); ++s)
    for (std::uint32_t n = 0; n < keys_per_segment[s]; ++n)
      segments_[cell_begin_[keys[next_key++]]++] = static_cast<std::uint32_t>(s);
  for (std::size_t k = cell_begin_.size() - 1; k > 0; --k) cell_begin_[k] = cell_begin_[k - 1];
  cell_begin_[0] = 0;
}

void LaneSpatialIndex::lanes_within(const geometry::Point& p, double radius_m, std::vector<LaneIndex>& out) const {
  out.clear();
  if (cell_begin_.empty() || !p.allFinite() || !(radius_m >= 0)) return;
  const double r2 = radius_m * radius_m;
  // Every lane point x within the radius is within pad_m of the cell of some point within (radius - pad) of p:
  // a query up to pad_m reads the one cell under p.
  const double extra = std::max(0.0, radius_m - pad_m_);
  const geometry::Point lo = p - origin_ - geometry::Point(extra, extra);
  const geometry::Point hi = p - origin_ + geometry::Point(extra, extra);
  const auto cx0 = std::max<std::int64_t>(0, clamped_cell(lo.x(), cell_m_, columns_));
  const auto cx1 = std::min<std::int64_t>(columns_ - 1, clamped_cell(hi.x(), cell_m_, columns_));
  const auto cy0 = std::max<std::int64_t>(0, clamped_cell(lo.y(), cell_m_, rows_));
  const auto cy1 = std::min<std::int64_t>(rows_ - 1, clamped_cell(hi.y(), cell_m_, rows_));
  const bool one_cell = cx0 == cx1 && cy0 == cy1;
  for (auto cy = cy0; cy <= cy1; ++cy) {
    for (auto cx = cx0; cx <= cx1; ++cx) {
      const auto key = static_cast<std::size_t>(cell_key(cx, cy));
      for (std::uint32_t k = cell_begin_[key]; k < cell_begin_[key + 1]; ++k) {
        const Vertex& a = vertices_[segments_[k]];
        const LaneIndex lane(a.lane);
        // In one cell a lane's segments are adjacent, so the last entry is the only possible duplicate.
        if (one_cell ? (!out.empty() && out.back() == lane) : std::find(out.begin(), out.end(), lane) != out.end())
          continue;
        const Vertex& b = (&a)[1];
        if (geometry::squared_distance_to_segment(p, geometry::Point(a.x, a.y), geometry::Point(b.x, b.y)) <= r2)
          out.push_back(lane);
      }
    }
  }
  if (!one_cell) std::sort(out.begin(), out.end());
}

}  // namespace actseq::map
