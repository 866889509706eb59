#include <algorithm>
#include <cmath>

#include "actseq/map/lane_graph.hpp"

namespace actseq::map {

namespace {
constexpr std::int64_t max_cells = 1 << 24;  // bounds memory for sparse, huge maps: cells grow instead
}

LaneSpatialIndex::LaneSpatialIndex(const std::vector<Lane>& lanes, double cell_m) : cell_m_(cell_m) {
  geometry::BoundingBox all;
  for (const auto& l : lanes) all.extend(l.bounds);
  if (all.empty()) return;
  origin_ = all.min;
  const auto grid = [&] {
    columns_ = static_cast<std::int64_t>(std::floor((all.max.x() - origin_.x()) / cell_m_)) + 1;
    rows_ = static_cast<std::int64_t>(std::floor((all.max.y() - origin_.y()) / cell_m_)) + 1;
  };
  grid();
  while (columns_ * rows_ > max_cells) {
    cell_m_ *= 2;
    grid();
  }

  // Pass 1: (cell, piece) pairs; consecutive segments of a lane in the same cell share one piece.
  // While collecting, a piece's first_point/point_count name segments of its lane; pass 2 copies the vertices.
  std::vector<std::pair<std::int64_t, Piece>> entries;
  const double half_diagonal = cell_m_ * std::sqrt(0.5);
  for (std::uint32_t li = 0; li < lanes.size(); ++li) {
    const auto& line = lanes[li].centerline;
    std::vector<std::int64_t> last_cells;  // cells the previous segment touched, with their entry index
    std::vector<std::size_t> last_entries;
    for (std::uint32_t s = 0; s + 1 < line.size(); ++s) {
      const geometry::Point& a = line[s];
      const geometry::Point& b = line[s + 1];
      const auto cx0 = static_cast<std::int64_t>(std::floor((std::min(a.x(), b.x()) - origin_.x()) / cell_m_));
      const auto cx1 = static_cast<std::int64_t>(std::floor((std::max(a.x(), b.x()) - origin_.x()) / cell_m_));
      const auto cy0 = static_cast<std::int64_t>(std::floor((std::min(a.y(), b.y()) - origin_.y()) / cell_m_));
      const auto cy1 = static_cast<std::int64_t>(std::floor((std::max(a.y(), b.y()) - origin_.y()) / cell_m_));
      std::vector<std::int64_t> cells;
      std::vector<std::size_t> cell_entries;
      for (auto cy = std::max<std::int64_t>(cy0, 0); cy <= std::min(cy1, rows_ - 1); ++cy)
        for (auto cx = std::max<std::int64_t>(cx0, 0); cx <= std::min(cx1, columns_ - 1); ++cx) {
          const geometry::Point cell_min = origin_ + geometry::Point(cx * cell_m_, cy * cell_m_);
          const geometry::Point centre = cell_min + geometry::Point(cell_m_ / 2, cell_m_ / 2);
          if (geometry::squared_distance_to_segment(centre, a, b) > half_diagonal * half_diagonal * 1.0001) continue;
          geometry::BoundingBox clipped;  // segment box clipped to the cell: a tighter filter
          clipped.min = a.cwiseMin(b).cwiseMax(cell_min);
          clipped.max = a.cwiseMax(b).cwiseMin(cell_min + geometry::Point(cell_m_, cell_m_));
          const std::int64_t key = cell_key(cx, cy);
          const auto found = std::find(last_cells.begin(), last_cells.end(), key);
          if (found != last_cells.end()) {
            const std::size_t e = last_entries[static_cast<std::size_t>(found - last_cells.begin())];
            entries[e].second.point_count = s + 2 - entries[e].second.first_point;
            entries[e].second.bounds.extend(clipped);
            cells.push_back(key);
            cell_entries.push_back(e);
          } else {
            entries.push_back({key, Piece{clipped, li, s, 2}});
            cells.push_back(key);
            cell_entries.push_back(entries.size() - 1);
          }
        }
      last_cells = std::move(cells);
      last_entries = std::move(cell_entries);
    }
  }
  // Pass 2: CSR by cell.
  std::stable_sort(entries.begin(), entries.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  cell_begin_.assign(static_cast<std::size_t>(columns_ * rows_) + 1, 0);
  for (const auto& e : entries) ++cell_begin_[static_cast<std::size_t>(e.first) + 1];
  for (std::size_t k = 1; k < cell_begin_.size(); ++k) cell_begin_[k] += cell_begin_[k - 1];
  pieces_.reserve(entries.size());
  for (auto& e : entries) {
    Piece piece = e.second;
    const auto& line = lanes[piece.lane].centerline;
    const auto first_vertex = piece.first_point;
    piece.first_point = static_cast<std::uint32_t>(points_.size());
    points_.insert(points_.end(), line.begin() + first_vertex, line.begin() + first_vertex + piece.point_count);
    pieces_.push_back(piece);
  }
}

void LaneSpatialIndex::lanes_within(const geometry::Point& p, double radius_m, std::vector<LaneIndex>& out) const {
  out.clear();
  if (cell_begin_.empty() || !p.allFinite() || !(radius_m >= 0)) return;
  const double r2 = radius_m * radius_m;
  const auto cx0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((p.x() - radius_m - origin_.x()) / cell_m_)));
  const auto cx1 = std::min<std::int64_t>(columns_ - 1, static_cast<std::int64_t>(std::floor((p.x() + radius_m - origin_.x()) / cell_m_)));
  const auto cy0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((p.y() - radius_m - origin_.y()) / cell_m_)));
  const auto cy1 = std::min<std::int64_t>(rows_ - 1, static_cast<std::int64_t>(std::floor((p.y() + radius_m - origin_.y()) / cell_m_)));
  for (auto cy = cy0; cy <= cy1; ++cy) {
    for (auto cx = cx0; cx <= cx1; ++cx) {
      const auto key = static_cast<std::size_t>(cell_key(cx, cy));
      for (std::uint32_t k = cell_begin_[key]; k < cell_begin_[key + 1]; ++k) {
        const Piece& piece = pieces_[k];
        if (piece.bounds.squared_distance(p) > r2) continue;
        const LaneIndex lane(piece.lane);
        if (std::find(out.begin(), out.end(), lane) != out.end()) continue;
        const geometry::Point* line = points_.data() + piece.first_point;
        for (std::uint32_t s = 0; s + 1 < piece.point_count; ++s) {
          if (geometry::squared_distance_to_segment(p, line[s], line[s + 1]) <= r2) {
            out.push_back(lane);
            break;
          }
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
}

}  // namespace actseq::map
