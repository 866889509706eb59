// Lane assignment: transition weights from the graph, the emission, and the Viterbi path on small maps.
#include <gtest/gtest.h>

#include <cmath>

#include "actseq/labeler/lane_assignment.hpp"
#include "actseq/test/map_builders.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::labeler {
namespace {

map::LaneIndex id(const map::LaneGraph& g, const std::string& external) { return *g.find(external); }

// The corridor of test::three_lane_corridor:
//   y=7.0   a2 ===============> b2 ===============>
//   y=3.5   a1 ===============> b1 ===============>
//   y=0.0   a0 ===============> b0 ===============>
TEST(GraphTransitionModel, WeighsTheGraphRelationsAsThePaper) {
  const auto g = test::three_lane_corridor();
  const GraphTransitionModel model{LaneAssignmentParams{}};
  const auto direct = [&](const char* a, const char* b) { return model.options(g, id(g, a), id(g, b)).direct; };
  EXPECT_EQ(direct("a0", "a0").kind, TransitionKind::stay);
  EXPECT_DOUBLE_EQ(direct("a0", "a0").log_weight, 0.0);
  EXPECT_EQ(direct("a0", "b0").kind, TransitionKind::successor);
  EXPECT_DOUBLE_EQ(direct("a0", "b0").log_weight, 0.0);
  EXPECT_EQ(direct("b0", "a0").kind, TransitionKind::predecessor);
  EXPECT_DOUBLE_EQ(direct("b0", "a0").log_weight, std::log(0.5));
  EXPECT_EQ(direct("a0", "a1").kind, TransitionKind::left_neighbour);
  EXPECT_DOUBLE_EQ(direct("a0", "a1").log_weight, std::log(0.3));
  EXPECT_EQ(direct("a1", "a0").kind, TransitionKind::right_neighbour);
  EXPECT_EQ(direct("a0", "a2").kind, TransitionKind::unconnected);
  EXPECT_DOUBLE_EQ(direct("a0", "a2").log_weight, std::log(0.001));
}

TEST(GraphTransitionModel, TwoLinksReachTheNeighbourOfTheSuccessor) {
  const auto g = test::three_lane_corridor();
  const GraphTransitionModel model{LaneAssignmentParams{}};
  const auto o = model.options(g, id(g, "a0"), id(g, "b1"));
  EXPECT_EQ(o.direct.kind, TransitionKind::unconnected);
  ASSERT_TRUE(o.two_hops);
  EXPECT_EQ(lane_change_side(o.two_hops->kind), 1);
  EXPECT_DOUBLE_EQ(o.two_hops->log_weight, std::log(0.3));
  EXPECT_FALSE(model.options(g, id(g, "a0"), id(g, "b2")).two_hops);  // two lane changes at once: no
  LaneAssignmentParams no_hops;
  no_hops.allow_two_hops = false;
  EXPECT_FALSE(GraphTransitionModel{no_hops}.options(g, id(g, "a0"), id(g, "b1")).two_hops);
}

TEST(LateralHeadingEmission, PrefersTheNearerLaneAndTheOneGoingTheSameWay) {
  const LaneAssignmentParams params;
  const LateralHeadingEmission emission(params);
  KinematicState east;
  east.velocity = geometry::Point(10, 0);
  geometry::Projection near_lane, far_lane, opposite;
  near_lane.distance_m = 0.5;
  far_lane.distance_m = 3.0;
  opposite.distance_m = 0.5;
  opposite.heading_rad = M_PI;
  EXPECT_GT(emission.log_probability(near_lane, east), emission.log_probability(far_lane, east));
  EXPECT_LT(emission.log_probability(opposite, east), emission.log_probability(near_lane, east) - 5);
  // The paper's model ignores the heading; so does a slow vehicle.
  LaneAssignmentParams paper = params;
  paper.use_heading = false;
  EXPECT_DOUBLE_EQ(LateralHeadingEmission(paper).log_probability(opposite, east),
                   LateralHeadingEmission(paper).log_probability(near_lane, east));
  KinematicState crawling;
  crawling.velocity = geometry::Point(0.5, 0);
  EXPECT_DOUBLE_EQ(emission.log_probability(opposite, crawling), emission.log_probability(near_lane, crawling));
}

TEST(AssignLanes, FollowsTheRoadAcrossALaneJointWithHighConfidence) {
  const auto g = test::three_lane_corridor(0.3);
  test::DriveSpec drive{{"a1", "b1"}, 60, 10, 8};
  const auto track = test::drive(g, drive);
  const auto states = smooth_track(track.samples, SmootherParams{});
  const auto result = assign_lanes(g, states, LaneAssignmentParams{});
  ASSERT_TRUE(std::holds_alternative<LanePath>(result));
  const auto& path = std::get<LanePath>(result);
  EXPECT_EQ(g.lane(path.lanes.front()).external_id, "a1");
  EXPECT_EQ(g.lane(path.lanes.back()).external_id, "b1");
  int successors = 0;
  for (std::size_t k = 0; k < path.lanes.size(); ++k) {
    successors += path.transitions[k] == TransitionKind::successor;
    EXPECT_GT(path.confidence[k], 0.9) << "step " << k;  // the joint is no doubt about where the car is
    EXPECT_GE(path.candidates[k], 3u);                   // three lanes within 5 m of the middle lane
  }
  EXPECT_EQ(successors, 1);
}

TEST(AssignLanes, AStepOffTheMapIsBridgedButALongerRunFails) {
  const auto g = test::straight_road();
  std::vector<KinematicState> states(20);
  for (std::size_t k = 0; k < states.size(); ++k) {
    states[k].t_s = 0.1 * static_cast<double>(k);
    states[k].position = geometry::Point(10 + static_cast<double>(k), 0);
    states[k].velocity = geometry::Point(10, 0);
  }
  states[8].position.y() = 30;  // one glitch
  const auto bridged = assign_lanes(g, states, LaneAssignmentParams{});
  ASSERT_TRUE(std::holds_alternative<LanePath>(bridged));
  EXPECT_TRUE(std::get<LanePath>(bridged).off_map[8]);
  for (std::size_t k = 8; k < 12; ++k) states[k].position.y() = 30;
  const auto failed = assign_lanes(g, states, LaneAssignmentParams{});
  ASSERT_TRUE(std::holds_alternative<NotLabelable>(failed));
  EXPECT_NE(std::get<NotLabelable>(failed).detail.find("off the map"), std::string::npos);
}

}  // namespace
}  // namespace actseq::labeler
