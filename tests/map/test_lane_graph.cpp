#include <gtest/gtest.h>

#include "actseq/core/error.hpp"
#include "actseq/test/map_builders.hpp"

namespace actseq::map {

// The 3-lane corridor of map_builders.hpp:
//   a2 ====> b2
//   a1 ====> b1
//   a0 ====> b0
class CorridorTest : public ::testing::Test {
 protected:
  LaneGraph graph = test::three_lane_corridor();
  LaneIndex id(const char* name) const { return *graph.find(name); }
};

TEST_F(CorridorTest, RelationsFollowTopology) {
  EXPECT_EQ(graph.size(), 6u);
  EXPECT_EQ(graph.relation(id("a0"), id("b0")), Relation::successor);
  EXPECT_EQ(graph.relation(id("b0"), id("a0")), Relation::predecessor);
  EXPECT_EQ(graph.relation(id("a0"), id("a1")), Relation::left_neighbour);
  EXPECT_EQ(graph.relation(id("a1"), id("a0")), Relation::right_neighbour);
  EXPECT_EQ(graph.relation(id("a0"), id("b1")), Relation::none);
  EXPECT_EQ(graph.relation(id("a0"), id("a0")), Relation::same);
  EXPECT_TRUE(graph.validate().empty());
}

TEST_F(CorridorTest, PredecessorsDerivedFromSuccessors) {
  const Lane& b1 = graph.lane(id("b1"));
  ASSERT_EQ(b1.predecessors.size(), 1u);
  EXPECT_EQ(b1.predecessors[0], id("a1"));
}

TEST_F(CorridorTest, ProjectionOntoLane) {
  const auto p = graph.project(id("a1"), {50, 4.0});
  EXPECT_NEAR(p.s_m, 50, 1e-9);
  EXPECT_NEAR(p.d_m, 0.5, 1e-9);
}

TEST(LaneGraphBuilder, ReportsEveryProblemAtOnce) {
  LaneGraphBuilder builder;
  LaneSpec a{.external_id = "a", .centerline = {{0, 0}, {1, 0}}, .successors = {"missing1"}};
  LaneSpec dup = a;
  dup.successors = {};
  LaneSpec degenerate{.external_id = "d", .centerline = {{5, 5}, {5, 5}}};
  LaneSpec nan{.external_id = "n", .centerline = {{0, std::nan("")}, {1, 1}}, .left_neighbour = "missing2"};
  builder.add(a);
  builder.add(dup);
  builder.add(degenerate);
  builder.add(nan);
  builder.add(LaneSpec{.external_id = "far", .centerline = {{0, 0}, {1, 2e90}}});  // a fuzzed file
  try {
    std::move(builder).build({}, "test.xml");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("test.xml"), std::string::npos);
    EXPECT_NE(what.find("lane a: duplicate id"), std::string::npos);
    EXPECT_NE(what.find("unknown successor id missing1"), std::string::npos);
    EXPECT_NE(what.find("lane d: degenerate centerline"), std::string::npos);
    EXPECT_NE(what.find("lane n: non-finite"), std::string::npos);
    EXPECT_NE(what.find("unknown left neighbour id missing2"), std::string::npos);
    EXPECT_NE(what.find("lane far: coordinate (1, 2e+90) is more than 1e9 m from the origin"), std::string::npos)
        << what;
  }
}

TEST(LaneGraphBuilder, BadIndexPadIsAConfigError) {
  LaneGraphBuilder builder;
  builder.add(LaneSpec{.external_id = "a", .centerline = {{0, 0}, {1, 0}}});
  EXPECT_THROW(std::move(builder).build({.index_pad_m = -1.0}), ConfigError);
}

TEST(LaneGraphBuilder, DropsUnknownReferencesWhenAsked) {
  LaneGraphBuilder builder;
  builder.add(LaneSpec{.external_id = "a", .centerline = {{0, 0}, {1, 0}}, .successors = {"outside"}});
  const LaneGraph graph = std::move(builder).build({.unknown_references = UnknownReferences::drop_with_warning});
  ASSERT_EQ(graph.build_warnings().size(), 1u);
  EXPECT_NE(graph.build_warnings()[0].find("outside"), std::string::npos);
  EXPECT_TRUE(graph.lane(*graph.find("a")).successors.empty());
}

TEST(LaneGraphValidate, FindsAsymmetricAndOppositeNeighbours) {
  LaneGraphBuilder builder;
  builder.add(LaneSpec{.external_id = "a", .centerline = {{0, 0}, {10, 0}}, .left_neighbour = "b"});
  builder.add(LaneSpec{.external_id = "b", .centerline = {{10, 3}, {0, 3}}});
  const auto problems = std::move(builder).build().validate();
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_NE(problems[0].find("does not name it"), std::string::npos);
  EXPECT_NE(problems[1].find("opposite way"), std::string::npos);
}

TEST(FourWayIntersection, TurnLanesAreMarked) {
  const LaneGraph graph = test::four_way_intersection(true);
  EXPECT_EQ(graph.lane(*graph.find("W>N")).turn, TurnDirection::left);
  EXPECT_EQ(graph.lane(*graph.find("W>S")).turn, TurnDirection::right);
  EXPECT_EQ(graph.lane(*graph.find("W>E")).turn, TurnDirection::none);
  EXPECT_EQ(graph.lane(*graph.find("W>W")).turn, TurnDirection::uturn);
  EXPECT_EQ(graph.relation(*graph.find("W_in"), *graph.find("W>N")), Relation::successor);
  EXPECT_EQ(graph.relation(*graph.find("W>N"), *graph.find("N_out")), Relation::successor);
  EXPECT_TRUE(graph.validate().empty()) << graph.validate().front();
}

}  // namespace actseq::map
