#include <gtest/gtest.h>

#include <numbers>

#include "actseq/map/geometry.hpp"

namespace actseq::geometry {

TEST(Geometry, ProjectionGivesArcLengthAndSignedOffset) {
  const std::vector<Point> line = {{0, 0}, {10, 0}, {10, 10}};
  const auto s = cumulative_arc_length(line);
  const auto left = project_onto_polyline(line, s, {5, 2});
  EXPECT_DOUBLE_EQ(left.s_m, 5);
  EXPECT_DOUBLE_EQ(left.d_m, 2);
  EXPECT_DOUBLE_EQ(left.heading_rad, 0);
  const auto right_of_second = project_onto_polyline(line, s, {12, 4});
  EXPECT_DOUBLE_EQ(right_of_second.s_m, 14);
  EXPECT_DOUBLE_EQ(right_of_second.d_m, -2);
  EXPECT_NEAR(right_of_second.heading_rad, std::numbers::pi / 2, 1e-12);
}

TEST(Geometry, WrapAngleAndHeadingChange) {
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-12);
  const std::vector<Point> left_turn = {{0, 0}, {5, 0}, {8, 2}, {10, 5}, {10, 10}};
  EXPECT_NEAR(total_heading_change(left_turn), std::numbers::pi / 2, 1e-9);
}

TEST(Geometry, ResampleKeepsEndsAndSpacing) {
  const std::vector<Point> line = {{0, 0}, {3, 0}, {3, 3}};
  const auto r = resample(line, 7);
  ASSERT_EQ(r.size(), 7u);
  EXPECT_TRUE(r.front().isApprox(Point(0, 0)));
  EXPECT_TRUE(r.back().isApprox(Point(3, 3)));
  EXPECT_TRUE(r[3].isApprox(Point(3, 0)));
}

}  // namespace actseq::geometry
