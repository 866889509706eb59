#include <gtest/gtest.h>

#include <random>

#include "actseq/test/map_builders.hpp"

namespace actseq::map {

namespace {
std::vector<LaneIndex> brute_force(const LaneGraph& graph, const geometry::Point& p, double r) {
  std::vector<LaneIndex> out;
  for (const Lane& lane : graph.lanes()) {
    for (std::size_t s = 0; s + 1 < lane.centerline.size(); ++s) {
      if (geometry::squared_distance_to_segment(p, lane.centerline[s], lane.centerline[s + 1]) <= r * r) {
        out.push_back(lane.index);
        break;
      }
    }
  }
  return out;
}
}  // namespace

TEST(LaneSpatialIndex, MatchesBruteForceOnRotatedIntersection) {
  const LaneGraph graph = test::four_way_intersection(true, 0.3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-120, 120);
  std::vector<LaneIndex> found;
  for (int i = 0; i < 5000; ++i) {
    const geometry::Point p(coord(rng), coord(rng));
    for (double r : {0.5, 5.0, 12.0}) {
      graph.lanes_within(p, r, found);
      ASSERT_EQ(found, brute_force(graph, p, r)) << "at " << p.transpose() << " r=" << r;
    }
  }
}

// A broken file (found by fuzzing): one vertex 3e8 m away made the grid huge and its long diagonal segment visit its
// whole bounding box (minutes). Cells now grow with the extent and a segment visits only the cells along it.
TEST(LaneSpatialIndex, FarOutlierVertexBuildsQuicklyAndStaysExact) {
  LaneGraphBuilder builder;
  for (int i = 0; i < 20; ++i) {
    LaneSpec spec;
    spec.external_id = std::string("l").append(std::to_string(i));  // not "l" + ...: GCC 12's false -Wrestrict
    spec.centerline = {{0.0, 4.0 * i}, {50.0, 4.0 * i + 1}, {100.0, 4.0 * i}};
    builder.add(std::move(spec));
  }
  LaneSpec outlier;
  outlier.external_id = "far";
  outlier.centerline = {{10.0, 10.0}, {3e8, 2e8}};
  builder.add(std::move(outlier));
  const LaneGraph graph = std::move(builder).build();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coord(-20, 120);
  std::vector<LaneIndex> found;
  for (int i = 0; i < 2000; ++i) {
    const geometry::Point p(coord(rng), coord(rng));
    graph.lanes_within(p, 5.0, found);
    ASSERT_EQ(found, brute_force(graph, p, 5.0)) << "at " << p.transpose();
  }
  const geometry::Point on_far_segment(1.5e8, 1e8 + 2.0);
  graph.lanes_within(on_far_segment, 5.0, found);
  EXPECT_EQ(found, brute_force(graph, on_far_segment, 5.0));
}

TEST(LaneSpatialIndex, CorridorLanesWithinFiveMetres) {
  const LaneGraph graph = test::three_lane_corridor();
  const auto lanes = graph.lanes_within({50, 0.5}, 5.0);
  ASSERT_EQ(lanes.size(), 2u);  // a0 and a1; a2 is 6.5 m away
  EXPECT_EQ(graph.lane(lanes[0]).external_id, "a0");
  EXPECT_EQ(graph.lane(lanes[1]).external_id, "a1");
  EXPECT_TRUE(graph.lanes_within({500, 500}, 5.0).empty());
}

}  // namespace actseq::map
