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

// Morton code: the bits of x and y interleaved, so cells close in the plane are mostly close in the order.
std::uint64_t z_order(std::uint32_t x, std::uint32_t y) {
  const auto spread = [](std::uint64_t v) {
    v = (v | (v << 16)) & 0x0000FFFF0000FFFFull;
    v = (v | (v << 8)) & 0x00FF00FF00FF00FFull;
    v = (v | (v << 4)) & 0x0F0F0F0F0F0F0F0Full;
    v = (v | (v << 2)) & 0x3333333333333333ull;
    return (v | (v << 1)) & 0x5555555555555555ull;
  };
  return spread(x) | (spread(y) << 1);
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
  // Lanes are stored in Z order of the cell of their first vertex: lanes close in space are close in memory, so a
  // query far from the previous one touches a few cache lines rather than one per lane of the cell.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> storage_order(lanes.size());
  for (std::uint32_t li = 0; li < lanes.size(); ++li) {
    const geometry::Point start = lanes[li].centerline.front() - origin_;
    const auto cx = static_cast<std::uint32_t>(
        std::clamp<std::int64_t>(clamped_cell(start.x(), cell_m_, columns_), 0, columns_ - 1));
    const auto cy =
        static_cast<std::uint32_t>(std::clamp<std::int64_t>(clamped_cell(start.y(), cell_m_, rows_), 0, rows_ - 1));
    storage_order[li] = {z_order(cx, cy), li};
  }
  std::sort(storage_order.begin(), storage_order.end());
  vertices_.reserve(vertex_count);
  for (const auto& [z, li] : storage_order)
    for (const auto& p : lanes[li].centerline) vertices_.push_back({p.x(), p.y(), li});

  // Pass 1 notes the cells of every segment, in segment order, and joins consecutive segments of a lane that share a
  // cell into one piece (at most 255 segments); pass 2 places the pieces by cell (a counting sort), so every cell
  // lists its pieces in storage order and the memory is the final index plus one cell key per piece.
  std::vector<std::uint32_t> keys;
  std::vector<std::uint32_t> firsts;
  std::vector<std::uint8_t> lengths;
  std::vector<std::uint32_t> last_keys, last_pieces;  // cells of the previous segment (ascending) and their pieces
  std::vector<std::uint32_t> cell_keys, cell_pieces;
  for (std::size_t s = 0; s + 1 < vertices_.size(); ++s) {
    if (vertices_[s].lane != vertices_[s + 1].lane) {  // s is a lane's last vertex: the next segment starts a lane
      last_keys.clear();
      last_pieces.clear();
      continue;
    }
    const geometry::Point a(vertices_[s].x, vertices_[s].y), b(vertices_[s + 1].x, vertices_[s + 1].y);
    cell_keys.clear();
    cell_pieces.clear();
    for_each_cell_near(a, b, [&](std::int64_t cell) {
      const auto key = static_cast<std::uint32_t>(cell);
      // Cells come row by row, left to right, so last_keys is sorted: a binary search keeps long segments that touch
      // many cells from costing (cells x cells) (found by fuzzing).
      const auto found = std::lower_bound(last_keys.begin(), last_keys.end(), key);
      std::size_t piece = keys.size();
      if (found != last_keys.end() && *found == key && lengths[last_pieces[found - last_keys.begin()]] < 255) {
        piece = last_pieces[found - last_keys.begin()];
        ++lengths[piece];
      } else {
        keys.push_back(key);
        firsts.push_back(static_cast<std::uint32_t>(s));
        lengths.push_back(1);
      }
      cell_keys.push_back(key);
      cell_pieces.push_back(static_cast<std::uint32_t>(piece));
    });
    std::swap(last_keys, cell_keys);
    std::swap(last_pieces, cell_pieces);
  }
  if (keys.size() >= std::numeric_limits<std::uint32_t>::max())
    throw GeometryError(fmt::format("spatial index would need {} cell entries (at most 2^32): cell size {} m, pad {} m",
                                    keys.size(), cell_m_, pad_m_));
  cell_begin_.assign(static_cast<std::size_t>(columns_ * rows_) + 1, 0);
  for (const std::uint32_t key : keys) ++cell_begin_[key + 1];
  for (std::size_t k = 1; k < cell_begin_.size(); ++k) cell_begin_[k] += cell_begin_[k - 1];
  piece_first_.resize(keys.size());
  piece_length_.resize(keys.size());
  // cell_begin_[key] serves as the cell's write cursor, then every cursor sits at the next cell's start: shift back.
  for (std::size_t piece = 0; piece < keys.size(); ++piece) {
    const std::uint32_t at = cell_begin_[keys[piece]]++;
    piece_first_[at] = firsts[piece];
    piece_length_[at] = lengths[piece];
  }
  for (std::size_t k = cell_begin_.size() - 1; k > 0; --k) cell_begin_[k] = cell_begin_[k - 1];
  cell_begin_[0] = 0;
}

void LaneSpatialIndex::lanes_within(const geometry::Point& p, double radius_m, std::vector<LaneIndex>& out) const {
  out.clear();
  if (cell_begin_.empty() || !p.allFinite() || !(radius_m >= 0)) return;
  const double r2 = radius_m * radius_m;
  const double r2_with_margin = r2 * (1 + 1e-9) + 1e-9;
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
        const Vertex* line = vertices_.data() + piece_first_[k];
        const LaneIndex lane(line->lane);
        // In one cell a lane's pieces are adjacent (stored together), so the last entry is the only possible
        // duplicate.
        if (one_cell ? (!out.empty() && out.back() == lane) : std::find(out.begin(), out.end(), lane) != out.end())
          continue;
        for (std::uint32_t segment = 0; segment < piece_length_[k]; ++segment) {
          const Vertex& a = line[segment];
          const Vertex& b = line[segment + 1];
          // Cheap reject first: the segment's box is beyond the radius (by more than rounding could make up, so the
          // exact test alone decides every segment near the radius).
          const double dx = std::max({std::min(a.x, b.x) - p.x(), p.x() - std::max(a.x, b.x), 0.0});
          const double dy = std::max({std::min(a.y, b.y) - p.y(), p.y() - std::max(a.y, b.y), 0.0});
          if (dx * dx + dy * dy > r2_with_margin) continue;
          if (geometry::squared_distance_to_segment(p, geometry::Point(a.x, a.y), geometry::Point(b.x, b.y)) <= r2) {
            out.push_back(lane);
            break;
          }
        }
      }
    }
  }
  std::sort(out.begin(), out.end());  // storage order is not lane order (a cell yields a handful of lanes)
}

}  // namespace actseq::map
