// Planar geometry over Eigen types: polylines, projection, angles. Free functions, metres and radians.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace actseq::geometry {

using Point = Eigen::Vector2d;

struct BoundingBox {
  Point min{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Point max{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  void extend(const Point& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const BoundingBox& b) {
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
  bool empty() const { return !(min.x() <= max.x()); }
  bool contains(const Point& p) const { return (p.array() >= min.array()).all() && (p.array() <= max.array()).all(); }
  // Squared distance from p to the box (0 inside).
  double squared_distance(const Point& p) const {
    const double dx = std::max({min.x() - p.x(), p.x() - max.x(), 0.0});
    const double dy = std::max({min.y() - p.y(), p.y() - max.y(), 0.0});
    return dx * dx + dy * dy;
  }
};

// Where a point falls on a polyline.
struct Projection {
  double s_m = 0;           // arc length of the foot point from the polyline start
  double d_m = 0;           // signed lateral offset: positive left of the direction of travel
  double heading_rad = 0;   // direction of the segment the foot lies on (math convention, from +x, CCW)
  double distance_m = 0;    // |d|, unless the point lies beyond an end (then the distance to that end)
  std::size_t segment = 0;  // index of the first vertex of the foot's segment
  Point foot = Point::Zero();
};

// Cumulative arc length, same size as `line`, starting at 0.
std::vector<double> cumulative_arc_length(std::span<const Point> line);
double polyline_length(std::span<const Point> line);
// Closest point on the polyline; `arc_length` is cumulative_arc_length(line). Needs >= 2 points.
Projection project_onto_polyline(std::span<const Point> line, std::span<const double> arc_length, const Point& p);
// Point at arc length s (clamped to the ends) and the heading there.
Point point_at(std::span<const Point> line, std::span<const double> arc_length, double s_m);
double heading_at(std::span<const Point> line, std::span<const double> arc_length, double s_m);
// `count` points equally spaced by arc length, both ends included (count >= 2).
std::vector<Point> resample(std::span<const Point> line, std::size_t count);
// Squared distance from p to segment [a, b]. Inline: it is the inner loop of every spatial query.
inline double squared_distance_to_segment(const Point& p, const Point& a, const Point& b) {
  const double abx = b.x() - a.x(), aby = b.y() - a.y();
  const double apx = p.x() - a.x(), apy = p.y() - a.y();
  const double len2 = abx * abx + aby * aby;
  double t = len2 > 0 ? (apx * abx + apy * aby) / len2 : 0.0;
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  const double dx = apx - t * abx, dy = apy - t * aby;
  return dx * dx + dy * dy;
}
// Angle wrapped to (-pi, pi].
double wrap_angle(double angle_rad);
// Signed heading change from the first to the last segment, wrapped (positive = left / CCW).
double total_heading_change(std::span<const Point> line);
// Heading of a segment a->b.
double heading(const Point& a, const Point& b);

}  // namespace actseq::geometry
