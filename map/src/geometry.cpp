#include "actseq/map/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace actseq::geometry {

std::vector<double> cumulative_arc_length(std::span<const Point> line) {
  std::vector<double> s(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i) s[i] = s[i - 1] + (line[i] - line[i - 1]).norm();
  return s;
}

double polyline_length(std::span<const Point> line) {
  double length = 0;
  for (std::size_t i = 1; i < line.size(); ++i) length += (line[i] - line[i - 1]).norm();
  return length;
}

double heading(const Point& a, const Point& b) { return std::atan2(b.y() - a.y(), b.x() - a.x()); }

Projection project_onto_polyline(std::span<const Point> line, std::span<const double> arc_length, const Point& p) {
  Projection best;
  double best_d2 = std::numeric_limits<double>::infinity();
  double best_t = 0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Point ab = line[i + 1] - line[i];
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - line[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d2 = (line[i] + t * ab - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best.segment = i;
      best_t = t;
    }
  }
  const Point& a = line[best.segment];
  const Point& b = line[best.segment + 1];
  const Point ab = b - a;
  const double seg_len = ab.norm();
  best.foot = a + best_t * ab;
  best.s_m = arc_length[best.segment] + best_t * seg_len;
  best.heading_rad = std::atan2(ab.y(), ab.x());
  best.distance_m = std::sqrt(best_d2);
  // Signed offset from the (infinite) segment line: beyond the ends it keeps its side.
  const double cross = seg_len > 0 ? (ab.x() * (p.y() - a.y()) - ab.y() * (p.x() - a.x())) / seg_len : 0.0;
  best.d_m = cross;
  return best;
}

Point point_at(std::span<const Point> line, std::span<const double> arc_length, double s_m) {
  if (s_m <= 0) return line.front();
  if (s_m >= arc_length.back()) return line.back();
  const auto it = std::upper_bound(arc_length.begin(), arc_length.end(), s_m);
  const std::size_t i = static_cast<std::size_t>(it - arc_length.begin()) - 1;
  const double seg = arc_length[i + 1] - arc_length[i];
  const double t = seg > 0 ? (s_m - arc_length[i]) / seg : 0.0;
  return line[i] + t * (line[i + 1] - line[i]);
}

double heading_at(std::span<const Point> line, std::span<const double> arc_length, double s_m) {
  const auto it = std::upper_bound(arc_length.begin(), arc_length.end(), s_m);
  std::size_t i = it == arc_length.begin() ? 0 : static_cast<std::size_t>(it - arc_length.begin()) - 1;
  i = std::min(i, line.size() - 2);
  return heading(line[i], line[i + 1]);
}

std::vector<Point> resample(std::span<const Point> line, std::size_t count) {
  const std::vector<double> s = cumulative_arc_length(line);
  std::vector<Point> out;
  out.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double target = count > 1 ? s.back() * static_cast<double>(k) / static_cast<double>(count - 1) : 0.0;
    out.push_back(point_at(line, s, target));
  }
  return out;
}

double wrap_angle(double angle_rad) {
  constexpr double two_pi = 2 * std::numbers::pi;
  double a = std::fmod(angle_rad + std::numbers::pi, two_pi);
  if (a <= 0) a += two_pi;
  return a - std::numbers::pi;
}

double total_heading_change(std::span<const Point> line) {
  // Sum of wrapped per-vertex turns: robust to headings crossing +-pi.
  double total = 0;
  for (std::size_t i = 1; i + 1 < line.size(); ++i)
    total += wrap_angle(heading(line[i], line[i + 1]) - heading(line[i - 1], line[i]));
  return total;
}

}  // namespace actseq::geometry
