// The map heuristic on synthetic lane-change and turn tracks, on the shared test maps (drawn in map_builders.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "actseq/core/error.hpp"
#include "actseq/predictor/map_heuristic.hpp"
#include "actseq/test/map_builders.hpp"
#include "actseq/test/prediction_samples.hpp"

namespace actseq::predictor {
namespace {

using data::Action;

data::Sample moving(double x, double y, double vx, double vy) {
  return test::moving_target(0, x, y, vx, vy, test::future_with(Action::cruise, 0, 0));
}

std::vector<float> predict(const data::Sample& s, const map::LaneGraph& lanes, const MapHeuristicParams& params = {}) {
  std::vector<float> out(150);
  map_heuristic_predict(s, lanes, params, 0.1, out);
  return out;
}

float p(const std::vector<float>& row, std::size_t step, Action a) {
  return row[step * 5 + static_cast<std::size_t>(a)];
}

constexpr float kSure = 0.96f;  // 1 - 5 x floor + floor with the default floor 0.01
constexpr float kNever = 0.01f;

// three_lane_corridor: lanes a0 (y 0), a1 (y 3.5), a2 (y 7), 3.5 m wide, driving +x; left is +y.
TEST(MapHeuristic, KeepingTheLaneIsCruise) {
  const auto row = predict(moving(50, 3.5, 10, 0), test::three_lane_corridor());
  for (std::size_t t : {0u, 15u, 29u}) {
    EXPECT_NEAR(p(row, t, Action::cruise), kSure, 1e-6);
    EXPECT_NEAR(p(row, t, Action::change_left), kNever, 1e-6);
  }
}

TEST(MapHeuristic, LaneChangeLastsUntilTheNeighboursCentre) {
  // On a1, 0.5 m left of its centre, moving left at 1.5 m/s: 3 m to a2's centre take 2 s, then cruise.
  const auto row = predict(moving(50, 4.0, 10, 1.5), test::three_lane_corridor());
  EXPECT_NEAR(p(row, 0, Action::change_left), kSure, 1e-6);
  EXPECT_NEAR(p(row, 19, Action::change_left), kSure, 1e-6);
  EXPECT_NEAR(p(row, 20, Action::cruise), kSure, 1e-6);
  // The same on a rotated corridor: only the lane frame matters.
  const double r = 0.7;
  const auto rotated = predict(moving(50 * std::cos(r) - 4 * std::sin(r), 50 * std::sin(r) + 4 * std::cos(r),
                                      10 * std::cos(r) - 1.5 * std::sin(r), 10 * std::sin(r) + 1.5 * std::cos(r)),
                               test::three_lane_corridor(r));
  for (std::size_t i = 0; i < row.size(); ++i) EXPECT_NEAR(rotated[i], row[i], 1e-5) << i;
}

TEST(MapHeuristic, ChangeFinishingIntoThisLaneAndWanderWithoutANeighbour) {
  // On a1, 0.5 m right of its centre, moving left at 1 m/s: a change from a0 ending in 0.5 s.
  const auto finishing = predict(moving(50, 3.0, 10, 1.0), test::three_lane_corridor());
  EXPECT_NEAR(p(finishing, 4, Action::change_left), kSure, 1e-6);
  EXPECT_NEAR(p(finishing, 5, Action::cruise), kSure, 1e-6);
  // On a0 moving right: no lane there, so in-lane wander, cruise.
  const auto wander = predict(moving(50, -0.3, 10, -1.0), test::three_lane_corridor());
  EXPECT_NEAR(p(wander, 0, Action::cruise), kSure, 1e-6);
  EXPECT_NEAR(p(wander, 0, Action::change_right), kNever, 1e-6);
}

TEST(MapHeuristic, SlowLateralMotionIsPartlyALaneChange) {
  // 0.5 m/s lies halfway between 0.25 (never) and 0.75 (sure).
  const auto row = predict(moving(50, 3.7, 10, -0.5), test::three_lane_corridor());
  EXPECT_NEAR(p(row, 0, Action::change_right), 0.5 * 0.95 + 0.01, 1e-6);
  EXPECT_NEAR(p(row, 0, Action::cruise), 0.5 * 0.95 + 0.01, 1e-6);
}

// four_way_intersection: W_in runs east along y = -1.75 and ends at the box (x = -10); from there W>N turns left,
// W>S right, W>E goes straight.
TEST(MapHeuristic, EveryBranchAheadIsEquallyLikely) {
  const auto row = predict(moving(-25, -1.75, 10, 0), test::four_way_intersection());
  EXPECT_NEAR(p(row, 5, Action::cruise), kSure, 1e-6);  // 6 m later still on W_in
  for (const Action a : {Action::turn_left, Action::turn_right, Action::cruise})
    EXPECT_NEAR(p(row, 20, a), 0.95 / 3 + 0.01, 1e-6);  // 21 m later: 6 m into one of the three
  EXPECT_NEAR(p(row, 20, Action::change_left), kNever, 1e-6);
}

TEST(MapHeuristic, OnATurnLaneTheTurnIsNow) {
  const map::LaneGraph lanes = test::four_way_intersection();
  const map::Lane& left = lanes.lane(*lanes.find("W>N"));
  const geometry::Point mid = left.centerline[7], next = left.centerline[8];
  const geometry::Point v = (next - mid).normalized() * 6.0;
  const auto row = predict(moving(mid.x(), mid.y(), v.x(), v.y()), lanes);
  EXPECT_NEAR(p(row, 0, Action::turn_left), kSure, 1e-6);
  EXPECT_NEAR(p(row, 29, Action::cruise), kSure, 1e-6);  // on N_out by then
}

TEST(MapHeuristic, AStandingCarTakesItsLanesDirection) {
  // Waiting halfway through the left turn, on a map turned by 1.5 rad: its velocity says nothing about its heading,
  // the lane it stands on does (the raster's heading rule), so it is still turning left.
  const map::LaneGraph lanes = test::four_way_intersection(false, 1.5);
  const geometry::Point at = lanes.lane(*lanes.find("W>N")).centerline[7];
  const auto row = predict(moving(at.x(), at.y(), 0, 0), lanes);
  EXPECT_NEAR(p(row, 0, Action::turn_left), kSure, 1e-6);
  EXPECT_NEAR(p(row, 29, Action::turn_left), kSure, 1e-6);
}

TEST(MapHeuristic, NoLaneNearbyIsCruiseAndBadParametersAreRefused) {
  const auto row = predict(moving(500, 500, 10, 0), test::three_lane_corridor());
  EXPECT_NEAR(p(row, 10, Action::cruise), kSure, 1e-6);
  MapHeuristicParams bad;
  bad.min_lateral_speed_mps = 1.0;  // above certain_lateral_speed_mps
  EXPECT_THROW(bad.validate(), ConfigError);
  bad = {};
  bad.class_floor = 0.3;
  EXPECT_THROW(bad.validate(), ConfigError);
}

}  // namespace
}  // namespace actseq::predictor
