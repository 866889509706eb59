// Argoverse 2 log-map JSON reader: a hand-made crop lane by lane, derived turns, crop warnings, broken files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/map/readers.hpp"

namespace actseq::map {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using ::testing::UnorderedElementsAre;

const std::filesystem::path kAv2Map =
    std::filesystem::path(TEST_DATA_DIR) / "maps" / "log_map_archive_0a1b2c3d-test____MIA_city_4242.json";

// tests/fixtures/maps/log_map_archive_0a1b2c3d-test____MIA_city_4242.json, lanes 3.5 m wide, x to the right:
//
//   12 <================ (opposite direction, y=7; AV2 calls it 11's left neighbour)      31 ^ (BUS, x=40)
//   11 ================> (y=3.5)                                                           |
//   10 ================> (y=0)  -> 20 straight (30..50) -> 30 (50..80)  21 left turn (BUS, radius 10)
//   13 ================> BIKE lane (y=-2.5): dropped                      22 right turn (radius 10)
//      x=0            x=30        23 gentle 40 degree curve  24 u-turn back towards y=7
// 10 also names successor 999 and predecessor 888, and 30 successor 777: outside the crop.
class Argoverse2Fixture : public ::testing::Test {
 protected:
  LaneGraph graph = read_argoverse2_json(kAv2Map);
  const Lane& lane(const char* id) const { return graph.lane(*graph.find(id)); }
  std::set<std::string> ids(const std::vector<LaneIndex>& lanes) const {
    std::set<std::string> out;
    for (LaneIndex i : lanes) out.insert(graph.lane(i).external_id);
    return out;
  }
};

TEST_F(Argoverse2Fixture, KeepsVehicleAndBusLanesDropsBike) {
  std::set<std::string> all;
  for (const Lane& l : graph.lanes()) all.insert(l.external_id);
  EXPECT_EQ(all, (std::set<std::string>{"10", "11", "12", "20", "21", "22", "23", "24", "30", "31"}));
  EXPECT_FALSE(lane("10").right_neighbour.has_value());  // 13 is a bike lane
}

TEST_F(Argoverse2Fixture, CenterlineIsTheMeanOfResampledBoundaries) {
  const Lane& l = lane("10");  // left boundary has 4 points, right 2: both resampled to 10
  ASSERT_EQ(l.centerline.size(), MapReadOptions{}.av2_centerline_points);
  for (std::size_t k = 0; k < l.centerline.size(); ++k) {
    EXPECT_NEAR(l.centerline[k].x(), 30.0 * static_cast<double>(k) / 9.0, 1e-9);
    EXPECT_NEAR(l.centerline[k].y(), 0.0, 1e-9);
  }
  EXPECT_NEAR(l.width_m, 3.5, 1e-9);
  // The left turn: boundaries of radius 8.25 (5 points) and 11.75 (9 points) around (30, 10).
  const Lane& left = lane("21");
  EXPECT_NEAR(left.centerline.front().x(), 30.0, 1e-3);
  EXPECT_NEAR(left.centerline.front().y(), 0.0, 1e-3);
  EXPECT_NEAR(left.centerline.back().x(), 40.0, 1e-3);
  EXPECT_NEAR(left.centerline.back().y(), 10.0, 1e-3);
  for (const auto& p : left.centerline) EXPECT_NEAR((p - geometry::Point(30, 10)).norm(), 10.0, 0.35);
  EXPECT_NEAR(left.width_m, 3.5, 0.1);
  MapReadOptions more_points;
  more_points.av2_centerline_points = 25;
  EXPECT_EQ(read_argoverse2_json(kAv2Map, more_points).lane(*graph.find("21")).centerline.size(), 25u);
}

TEST_F(Argoverse2Fixture, TurnsDerivedFromHeadingChange) {
  EXPECT_EQ(lane("20").turn, TurnDirection::none);
  EXPECT_EQ(lane("21").turn, TurnDirection::left);
  EXPECT_EQ(lane("22").turn, TurnDirection::right);
  EXPECT_EQ(lane("24").turn, TurnDirection::uturn);
  EXPECT_EQ(lane("10").turn, TurnDirection::none);
  EXPECT_TRUE(lane("21").in_intersection);
  EXPECT_FALSE(lane("10").in_intersection);
  EXPECT_FALSE(lane("21").has_traffic_control);  // AV2 has no such attribute
  // Lane 23 bends by about 36 degrees along its resampled centerline: a turn at the default 30, not at 40.
  EXPECT_EQ(lane("23").turn, TurnDirection::left);
  MapReadOptions strict;
  strict.av2_turn_threshold_deg = 40;
  const LaneGraph strict_graph = read_argoverse2_json(kAv2Map, strict);
  EXPECT_EQ(strict_graph.lane(*strict_graph.find("23")).turn, TurnDirection::none);
  EXPECT_EQ(strict_graph.lane(*strict_graph.find("21")).turn, TurnDirection::left);
}

TEST_F(Argoverse2Fixture, TopologyAndCropWarnings) {
  EXPECT_EQ(ids(lane("10").successors), (std::set<std::string>{"20", "21", "22", "23", "24"}));
  EXPECT_TRUE(lane("10").predecessors.empty());
  EXPECT_EQ(ids(lane("31").predecessors), (std::set<std::string>{"21"}));
  EXPECT_EQ(lane("10").left_neighbour, graph.find("11"));
  EXPECT_EQ(lane("11").right_neighbour, graph.find("10"));
  // 11 and 12 run opposite ways: not neighbours in the lane graph.
  EXPECT_FALSE(lane("11").left_neighbour.has_value());
  EXPECT_FALSE(lane("12").left_neighbour.has_value());
  EXPECT_THAT(graph.build_warnings(),
              UnorderedElementsAre(HasSubstr("unknown successor id 999"), HasSubstr("unknown predecessor id 888"),
                                   HasSubstr("unknown successor id 777")));
}

TEST_F(Argoverse2Fixture, ReadMapFindsFormatAndCity) {
  const LoadedMap loaded = read_map(kAv2Map);
  EXPECT_EQ(loaded.format, MapFormat::argoverse2);
  EXPECT_EQ(loaded.city, "MIA");
  EXPECT_EQ(loaded.graph.size(), graph.size());
}

// One lane segment with id 5 whose fields can be overridden by `patch` (JSON members, without braces).
std::string one_segment(const std::string& patch = "", const std::string& left_x1 = "10") {
  return "{\"lane_segments\": {\n"
         " \"5\": {\"id\": 5, \"is_intersection\": false, \"lane_type\": \"VEHICLE\",\n"
         "  \"left_lane_boundary\": [{\"x\": 0, \"y\": 1.5, \"z\": 0}, {\"x\": " +
         left_x1 +
         ", \"y\": 1.5, \"z\": 0}],\n"
         "  \"right_lane_boundary\": [{\"x\": 0, \"y\": -1.5, \"z\": 0}, {\"x\": 10, \"y\": -1.5, \"z\": 0}],\n"
         "  \"successors\": [], \"predecessors\": [], \"left_neighbor_id\": null, \"right_neighbor_id\": null" +
         patch + "}\n}}\n";
}

TEST(Argoverse2ReaderErrors, ValidSegmentReads) {
  const LaneGraph graph = parse_argoverse2_json(one_segment(), "ok.json");
  ASSERT_EQ(graph.size(), 1u);
  EXPECT_NEAR(graph.lane(LaneIndex(0)).width_m, 3.0, 1e-12);
  EXPECT_NEAR(graph.lane(LaneIndex(0)).length_m(), 10.0, 1e-12);
}

TEST(Argoverse2ReaderErrors, TruncatedAndEmptyFilesGiveTheLine) {
  const std::string text = one_segment();
  EXPECT_THAT([&] { parse_argoverse2_json(text.substr(0, text.find("right_lane_boundary")), "cut.json"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("cut.json:4:"), HasSubstr("invalid JSON"))));
  EXPECT_THAT([] { parse_argoverse2_json("", "empty.json"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("empty.json:1:"), HasSubstr("invalid JSON"))));
  EXPECT_THAT([] { parse_argoverse2_json("[1, 2]", "array.json"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("array.json"), HasSubstr("not a JSON object"))));
  EXPECT_THAT([] { parse_argoverse2_json("{\"lane_segments\": {}}", "nothing.json"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("nothing.json"), HasSubstr("no VEHICLE or BUS lanes"))));
  EXPECT_THAT([] { parse_argoverse2_json("{\"drivable_areas\": {}}", "none.json"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("none.json"), HasSubstr("no \"lane_segments\""))));
}

TEST(Argoverse2ReaderErrors, BadNumbersNameTheLaneAndPoint) {
  // JSON has no NaN literal: a NaN written by a careless exporter is a syntax error with its line.
  EXPECT_THAT([] { parse_argoverse2_json(one_segment("", "NaN"), "nan.json"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("nan.json:3:"), HasSubstr("invalid JSON"))));
  EXPECT_THAT([] { parse_argoverse2_json(one_segment("", "1e999"), "inf.json"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("inf.json:3:"), HasSubstr("number overflow"))));
  EXPECT_THAT([] { parse_argoverse2_json(one_segment("", "\"ten\""), "s.json"); },
              ThrowsMessage<InputError>(
                  AllOf(HasSubstr("s.json"), HasSubstr("left_lane_boundary[1].x: \"ten\" is not a finite number"))));
  EXPECT_THAT([] { parse_argoverse2_json(one_segment("", "0"), "zero.json"); },
              ThrowsMessage<InputError>(
                  AllOf(HasSubstr("zero.json"), HasSubstr("left_lane_boundary: needs two distinct points"))));
}

TEST(Argoverse2ReaderErrors, BadFieldsNameTheLane) {
  const auto fails_with = [](const std::string& text, const std::string& message) {
    EXPECT_THAT(
        [&] { parse_argoverse2_json(text, "f.json"); },
        ThrowsMessage<InputError>(AllOf(HasSubstr("f.json"), HasSubstr("lane_segments[\"5\"]"), HasSubstr(message))));
  };
  const std::string text = one_segment();
  std::string no_type = text;
  no_type.erase(no_type.find("\"lane_type\""), std::string("\"lane_type\": \"VEHICLE\",").size());
  fails_with(no_type, "missing \"lane_type\"");
  std::string bad_id = text;
  bad_id.replace(bad_id.find("\"id\": 5"), 7, "\"id\": \"five\"");
  fails_with(bad_id, "\"five\" is not an integer id");
  std::string bad_successor = text;
  bad_successor.replace(bad_successor.find("\"successors\": []"), 16, "\"successors\": [1.5]");
  fails_with(bad_successor, "successors: 1.5 is not an integer id");
  std::string bad_flag = text;
  bad_flag.replace(bad_flag.find("\"is_intersection\": false"), 24, "\"is_intersection\": \"no\"");
  fails_with(bad_flag, "is not true or false");
}

TEST(Argoverse2ReaderErrors, DuplicateLaneIds) {
  const std::string segment = one_segment();
  const std::string body = segment.substr(segment.find(" \"5\""), segment.rfind('}') - 1 - segment.find(" \"5\""));
  const std::string same_key = "{\"lane_segments\": {\n" + body + ",\n" + body + "}}";
  EXPECT_THAT([&] { parse_argoverse2_json(same_key, "dup.json"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("dup.json"), HasSubstr("duplicate lane id 5"))));
  std::string other_key = body;
  other_key.replace(other_key.find("\"5\""), 3, "\"6\"");
  const std::string same_id = "{\"lane_segments\": {\n" + body + ",\n" + other_key + "}}";
  EXPECT_THAT([&] { parse_argoverse2_json(same_id, "dup.json"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("dup.json"), HasSubstr("duplicate lane id 5"))));
}

TEST(Argoverse2Reader, OutOfCropReferencesAreWarningsEvenUnderAStrictPolicy) {
  MapReadOptions options;
  options.build.unknown_references = UnknownReferences::error;
  // Members repeated in the patch override one_segment's defaults (the last one wins inside a segment).
  const LaneGraph graph =
      parse_argoverse2_json(one_segment(", \"successors\": [41], \"left_neighbor_id\": 42"), "crop.json", options);
  EXPECT_TRUE(graph.lane(LaneIndex(0)).successors.empty());
  EXPECT_FALSE(graph.lane(LaneIndex(0)).left_neighbour.has_value());
  EXPECT_THAT(graph.build_warnings(),
              UnorderedElementsAre(HasSubstr("unknown successor id 41"), HasSubstr("unknown left neighbour id 42")));
}

// Issue 9, class 4: tests/fixtures/av2_turn_chain/ (make_fixtures.py), lanes 3.5 m wide, right turns curve to -y.
//
//   f  11 ==> 12 J (15 right) -> 13 connector (65 right, no neighbours) -> 14
//   f2 21 ==> 22 connector (60 right, no neighbours) -> 23 J (15 right) -> 24
//   g  31 / 35 ==> 32 / 36 J (15 right) -> 33 / 37 road bend (50 right, 33 and 37 are neighbours) -> 34 / 38
//   h  41 ==> 42 J (15 right) -> 43 connector curving left (60) -> 44
//   k  51 ==> 52 J (straight, 1 right) -> 53 connector (70 right, no neighbours) -> 54
const std::filesystem::path kChainMap =
    std::filesystem::path(TEST_DATA_DIR) / "av2_turn_chain" / "log_map_archive_turn-chain____TST_city_4.json";

TurnDirection turn_of(const LaneGraph& graph, const char* id) { return graph.lane(*graph.find(id)).turn; }

// (f) The junction lane alone curves 15 degrees (below the 30 degree threshold); with the connector after (or
// before) it that carries the rest of the turn, it is a right turn. The connectors stay none (not in a junction).
TEST(Argoverse2TurnChain, SlightJunctionCurvePlusStrongConnectorIsATurn) {
  const LaneGraph graph = read_argoverse2_json(kChainMap);
  EXPECT_EQ(turn_of(graph, "12"), TurnDirection::right);
  EXPECT_EQ(turn_of(graph, "23"), TurnDirection::right);
  EXPECT_EQ(turn_of(graph, "13"), TurnDirection::none);
  EXPECT_EQ(turn_of(graph, "22"), TurnDirection::none);
}

// The options still decide: no chains (connector length 0) is the reader before issue 9, and the threshold applies
// to the chain's change (about 75 degrees here) as it does to a lane's own.
TEST(Argoverse2TurnChain, OptionsTurnItOffAndKeepTheThreshold) {
  MapReadOptions no_chains;
  no_chains.av2_chain_max_connector_length_m = 0;
  EXPECT_EQ(turn_of(read_argoverse2_json(kChainMap, no_chains), "12"), TurnDirection::none);
  MapReadOptions short_connectors;
  short_connectors.av2_chain_max_connector_length_m = 10;  // connector 13 is 11.3 m long
  EXPECT_EQ(turn_of(read_argoverse2_json(kChainMap, short_connectors), "12"), TurnDirection::none);
  MapReadOptions strict;
  strict.av2_turn_threshold_deg = 85;
  EXPECT_EQ(turn_of(read_argoverse2_json(kChainMap, strict), "12"), TurnDirection::none);
  MapReadOptions lenient;
  lenient.av2_turn_threshold_deg = 60;
  EXPECT_EQ(turn_of(read_argoverse2_json(kChainMap, lenient), "12"), TurnDirection::right);
  MapReadOptions any_own_curve;  // the junction lane's own curve is what keeps k's road bend out of the chain
  any_own_curve.av2_chain_min_own_deg = 0;
  EXPECT_EQ(turn_of(read_argoverse2_json(kChainMap, any_own_curve), "52"), TurnDirection::right);
  MapReadOptions bad;
  bad.av2_chain_min_own_deg = 40;  // not below the turn threshold
  EXPECT_THROW(read_argoverse2_json(kChainMap, bad), ConfigError);
  bad = {};
  bad.av2_chain_max_connector_length_m = -1;
  EXPECT_THROW(read_argoverse2_json(kChainMap, bad), ConfigError);
}

// (g) A road with neighbours bending after the same slight junction curve is the road's bend, not a turn; nor is a
// single-lane road's bend after a straight junction lane (the junction lane must curve that way itself).
TEST(Argoverse2TurnChain, RoadBendAfterAJunctionStaysNone) {
  const LaneGraph graph = read_argoverse2_json(kChainMap);
  EXPECT_EQ(turn_of(graph, "32"), TurnDirection::none);
  EXPECT_EQ(turn_of(graph, "36"), TurnDirection::none);
  EXPECT_EQ(turn_of(graph, "52"), TurnDirection::none);
}

// (h) A connector curving the other way does not add up: 15 right and 60 left is neither a right nor a left turn.
TEST(Argoverse2TurnChain, ConnectorCurvingTheOtherWayDoesNotCount) {
  const LaneGraph graph = read_argoverse2_json(kChainMap);
  EXPECT_EQ(turn_of(graph, "42"), TurnDirection::none);
}

// The chain only restores lost directions: the hand-made crop above keeps every turn it had.
TEST(Argoverse2TurnChain, LanesThatAreTurnsOnTheirOwnKeepTheirTurn) {
  const LaneGraph graph = read_argoverse2_json(kAv2Map);
  EXPECT_EQ(turn_of(graph, "20"), TurnDirection::none);
  EXPECT_EQ(turn_of(graph, "21"), TurnDirection::left);
  EXPECT_EQ(turn_of(graph, "22"), TurnDirection::right);
  EXPECT_EQ(turn_of(graph, "24"), TurnDirection::uturn);
}

}  // namespace
}  // namespace actseq::map
