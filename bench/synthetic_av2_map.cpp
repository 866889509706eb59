#include "synthetic_av2_map.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <vector>

namespace actseq::bench {

namespace {

using Point = Eigen::Vector2d;

nlohmann::json boundary(const std::vector<Point>& centre, double offset) {
  nlohmann::json pts = nlohmann::json::array();
  for (std::size_t i = 0; i < centre.size(); ++i) {
    const Point dir = (centre[std::min(i + 1, centre.size() - 1)] - centre[i == 0 ? 0 : i - 1]).normalized();
    const Point left(-dir.y(), dir.x());
    const Point p = centre[i] + left * offset;
    pts.push_back({{"x", p.x()}, {"y", p.y()}, {"z", 0.0}});
  }
  return pts;
}

}  // namespace

std::string synthetic_av2_city(const SyntheticCityParams& params, std::size_t* lane_segments) {
  const Eigen::Rotation2Dd rot(params.rotation_deg * std::numbers::pi / 180.0);
  const double width = 3.5;
  const double box = params.lanes_per_direction * width + 2.0;  // intersection half-size
  nlohmann::json segments = nlohmann::json::object();
  long next_id = 1000;
  const auto add = [&](const std::vector<Point>& centre, bool intersection, std::vector<long> succ) {
    std::vector<Point> rotated;
    for (const auto& p : centre) rotated.push_back(rot * p);
    const long id = next_id++;
    segments[std::to_string(id)] = {{"id", id},
                                    {"is_intersection", intersection},
                                    {"lane_type", "VEHICLE"},
                                    {"left_lane_boundary", boundary(rotated, width / 2)},
                                    {"right_lane_boundary", boundary(rotated, -width / 2)},
                                    {"left_lane_mark_type", "DASHED_WHITE"},
                                    {"right_lane_mark_type", "SOLID_WHITE"},
                                    {"successors", succ},
                                    {"predecessors", nlohmann::json::array()},
                                    {"left_neighbor_id", nullptr},
                                    {"right_neighbor_id", nullptr}};
    return id;
  };
  const auto line = [](Point a, Point b, int n) {
    std::vector<Point> pts;
    for (int i = 0; i < n; ++i) pts.push_back(a + (b - a) * (double(i) / (n - 1)));
    return pts;
  };
  // Streets: for each pair of adjacent intersections, both directions, each lane split into segments.
  const double L = params.block_m;
  for (int i = 0; i < params.blocks; ++i) {
    for (int j = 0; j < params.blocks; ++j) {
      const Point node(i * L, j * L);
      for (const Point& dir : {Point(1, 0), Point(0, 1)}) {
        if ((dir.x() > 0 && i + 1 >= params.blocks) || (dir.y() > 0 && j + 1 >= params.blocks)) continue;
        for (const double sign : {1.0, -1.0}) {
          const Point travel = dir * sign;
          const Point right(travel.y(), -travel.x());
          const Point start = (sign > 0 ? node : Point(node + dir * L)) + travel * box;
          const Point end = (sign > 0 ? Point(node + dir * L) : node) - travel * box;
          std::vector<std::vector<long>> ids(params.lanes_per_direction);
          for (int k = 0; k < params.lanes_per_direction; ++k) {
            const Point off = right * (width * (k + 0.5));
            for (int s = 0; s < params.segments_per_street; ++s) {
              const Point a = start + (end - start) * (double(s) / params.segments_per_street) + off;
              const Point b = start + (end - start) * (double(s + 1) / params.segments_per_street) + off;
              ids[k].push_back(add(line(a, b, 10), false, {}));
            }
          }
          // Chain successors and neighbours (k = 0 is the leftmost lane).
          for (int k = 0; k < params.lanes_per_direction; ++k)
            for (int s = 0; s < params.segments_per_street; ++s) {
              auto& seg = segments[std::to_string(ids[k][s])];
              if (s + 1 < params.segments_per_street) seg["successors"].push_back(ids[k][s + 1]);
              if (k > 0) seg["left_neighbor_id"] = ids[k - 1][s];
              if (k + 1 < params.lanes_per_direction) seg["right_neighbor_id"] = ids[k + 1][s];
            }
          // A connector through the next intersection (straight; turns add curved ones below).
          const Point through_a = end + right * (width * 0.5);
          add(line(through_a, through_a + travel * (2 * box), 10), true, {});
          const Point turn_end = through_a + travel * box + right * box;
          std::vector<Point> arc;
          for (int q = 0; q < 10; ++q) {
            const double t = q / 9.0;
            const Point ctrl = through_a + travel * box;
            arc.push_back((1 - t) * (1 - t) * through_a + 2 * (1 - t) * t * ctrl + t * t * turn_end);
          }
          add(arc, true, {999999999});  // points outside the crop, as AV2 crops do
        }
      }
    }
  }
  if (lane_segments) *lane_segments = segments.size();
  nlohmann::json map = {{"lane_segments", segments},
                        {"pedestrian_crossings", nlohmann::json::object()},
                        {"drivable_areas", nlohmann::json::object()}};
  return map.dump();
}

}  // namespace actseq::bench
