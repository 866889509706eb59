#include "actseq/test/map_builders.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

namespace actseq::test {

using geometry::Point;

namespace {

Point rotate(const Point& p, double rotation_rad) { return Eigen::Rotation2Dd(rotation_rad) * p; }

std::vector<Point> straight(const Point& a, const Point& b, double rotation_rad, int points = 11) {
  std::vector<Point> line;
  line.reserve(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i)
    line.push_back(rotate(a + (b - a) * (static_cast<double>(i) / (points - 1)), rotation_rad));
  return line;
}

std::vector<Point> cubic(const Point& p0, const Point& p1, const Point& p2, const Point& p3, double rotation_rad,
                         int points = 16) {
  std::vector<Point> line;
  for (int i = 0; i < points; ++i) {
    const double t = static_cast<double>(i) / (points - 1);
    const double u = 1 - t;
    line.push_back(rotate(u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3, rotation_rad));
  }
  return line;
}

map::LaneSpec lane(std::string id, std::vector<Point> line, std::vector<std::string> successors = {}) {
  map::LaneSpec spec;
  spec.external_id = std::move(id);
  spec.centerline = std::move(line);
  spec.successors = std::move(successors);
  spec.width_m = 3.5;
  return spec;
}

}  // namespace

map::LaneGraph straight_road(double rotation_rad) {
  map::LaneGraphBuilder builder;
  builder.add(lane("a", straight({0, 0}, {100, 0}, rotation_rad), {"b"}));
  builder.add(lane("b", straight({100, 0}, {200, 0}, rotation_rad)));
  return std::move(builder).build();
}

map::LaneGraph three_lane_corridor(double rotation_rad) {
  map::LaneGraphBuilder builder;
  for (int k = 0; k < 3; ++k) {
    const double y = 3.5 * k;
    for (const char* part : {"a", "b"}) {
      const bool first = part[0] == 'a';
      auto spec = lane(std::string(part) + std::to_string(k),
                       straight({first ? 0.0 : 100.0, y}, {first ? 100.0 : 200.0, y}, rotation_rad, 21));
      if (first) spec.successors = {std::string("b").append(std::to_string(k))};  // not "b" + ...: GCC 12 -Wrestrict
      if (k < 2) spec.left_neighbour = std::string(part) + std::to_string(k + 1);
      if (k > 0) spec.right_neighbour = std::string(part) + std::to_string(k - 1);
      builder.add(std::move(spec));
    }
  }
  return std::move(builder).build();
}

map::LaneGraph four_way_intersection(bool with_uturns, double rotation_rad) {
  struct Arm {
    std::string name;
    Point inward;  // direction of travel of the approach lane, towards the box
  };
  // Right-hand traffic: the approach lane lies to the right of the arm's axis.
  const std::vector<Arm> arms = {{"W", {1, 0}}, {"S", {0, 1}}, {"E", {-1, 0}}, {"N", {0, -1}}};
  constexpr double box = 10.0;
  constexpr double half = 1.75;
  constexpr double length = 100.0;
  map::LaneGraphBuilder builder;
  const auto right_of = [](const Point& d) { return Point(d.y(), -d.x()); };
  const auto entry_point = [&](const Arm& a) { return Point(-a.inward * box + right_of(a.inward) * half); };
  const auto exit_point = [&](const Arm& to) {  // leaving along -to.inward... exit lane heads away from the box
    const Point outward = -to.inward;
    return Point(outward * box + right_of(outward) * half);
  };
  for (const Arm& a : arms) {
    // Approach lane ends at the box edge; exit lane starts at the box edge heading away.
    const Point in_end = entry_point(a);
    builder.add(lane(a.name + "_in", straight(in_end - a.inward * length, in_end, rotation_rad)));
    const Point outward = -a.inward;
    const Point out_start = outward * box + right_of(outward) * half;
    builder.add(lane(a.name + "_out", straight(out_start, out_start + outward * length, rotation_rad)));
  }
  std::vector<map::LaneSpec> connectors;
  for (const Arm& from : arms) {
    for (const Arm& to : arms) {
      const Point heading_in = from.inward;
      const Point heading_out = -to.inward;  // the exit lane of arm `to` heads away from the box
      const double cross = heading_in.x() * heading_out.y() - heading_in.y() * heading_out.x();
      const double dot = heading_in.dot(heading_out);
      map::TurnDirection turn = map::TurnDirection::none;
      if (&from == &to) {
        if (!with_uturns) continue;
        turn = map::TurnDirection::uturn;
      } else if (dot > 0.5) {
        turn = map::TurnDirection::none;
      } else {
        turn = cross > 0 ? map::TurnDirection::left : map::TurnDirection::right;
      }
      const Point p0 = entry_point(from);
      const Point p3 = exit_point(to);
      const double reach = turn == map::TurnDirection::uturn ? 6.0 : (p3 - p0).norm() * 0.4;
      auto spec =
          lane(from.name + ">" + to.name,
               cubic(p0, p0 + heading_in * reach, p3 - heading_out * reach, p3, rotation_rad), {to.name + "_out"});
      spec.predecessors = {from.name + "_in"};
      spec.turn = turn;
      spec.in_intersection = true;
      spec.has_traffic_control = true;
      builder.add(std::move(spec));
    }
  }
  return std::move(builder).build();
}

}  // namespace actseq::test
