// SUMO .net.xml reader: a hand-written network lane by lane, bad input, and networks made by netgenerate.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <pugixml.hpp>
#include <set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::map {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const std::filesystem::path kSmallNet = std::filesystem::path(TEST_DATA_DIR) / "maps" / "small.net.xml";

// tests/fixtures/maps/small.net.xml: a traffic-light junction J at the origin.
//
//                       north_0 (cars) north_1 (bikes only: dropped)
//                          ^
//                          | :J_5_0 (second piece of the left turn, after an internal junction)
//                          | :J_1_0 (left turn, first piece)
//   back_0  <------ :J_2_0 (u-turn)
//   in_2    ------>  +---J---+  out_0 ------> beyond_0 (no internal lanes at E: a direct connection)
//   in_1    ------>  :J_0_0 (straight) ---^
//   in_0 (sidewalk: dropped), plus a crossing, a walking area and a bike-only internal lane :J_6_0 (dropped)
class SmallSumoNet : public ::testing::Test {
 protected:
  LaneGraph graph = read_sumo_net(kSmallNet);
  const Lane& lane(const char* id) const { return graph.lane(*graph.find(id)); }
  std::vector<std::string> successors(const char* id) const {
    std::vector<std::string> ids;
    for (LaneIndex s : lane(id).successors) ids.push_back(graph.lane(s).external_id);
    std::sort(ids.begin(), ids.end());
    return ids;
  }
};

TEST_F(SmallSumoNet, KeepsCarLanesOnly) {
  std::set<std::string> ids;
  for (const Lane& l : graph.lanes()) ids.insert(l.external_id);
  EXPECT_EQ(ids, (std::set<std::string>{"in_1", "in_2", "back_0", "out_0", "beyond_0", "north_0", ":J_0_0", ":J_1_0",
                                        ":J_2_0", ":J_5_0"}));
}

TEST_F(SmallSumoNet, SuccessorsGoThroughInternalLanes) {
  EXPECT_EQ(successors("in_1"), (std::vector<std::string>{":J_0_0"}));  // the bike connection via :J_6_0 is skipped
  EXPECT_EQ(successors("in_2"), (std::vector<std::string>{":J_1_0", ":J_2_0"}));
  EXPECT_EQ(successors(":J_0_0"), (std::vector<std::string>{"out_0"}));
  EXPECT_EQ(successors(":J_1_0"), (std::vector<std::string>{":J_5_0"}));
  EXPECT_EQ(successors(":J_5_0"), (std::vector<std::string>{"north_0"}));
  EXPECT_EQ(successors(":J_2_0"), (std::vector<std::string>{"back_0"}));
  EXPECT_EQ(successors("out_0"), (std::vector<std::string>{"beyond_0"}));  // no via: lane to lane directly
  EXPECT_TRUE(successors("north_0").empty());
  EXPECT_EQ(graph.relation(*graph.find("north_0"), *graph.find(":J_5_0")), Relation::predecessor);
}

TEST_F(SmallSumoNet, InternalLanesCarryTurnAndTrafficLight) {
  EXPECT_EQ(lane(":J_0_0").turn, TurnDirection::none);
  EXPECT_EQ(lane(":J_1_0").turn, TurnDirection::left);
  EXPECT_EQ(lane(":J_5_0").turn, TurnDirection::left);
  EXPECT_EQ(lane(":J_2_0").turn, TurnDirection::uturn);
  for (const char* id : {":J_0_0", ":J_1_0", ":J_5_0", ":J_2_0"}) {
    EXPECT_TRUE(lane(id).in_intersection) << id;
    EXPECT_TRUE(lane(id).has_traffic_control) << id;
  }
  for (const char* id : {"in_1", "in_2", "out_0", "beyond_0", "north_0", "back_0"}) {
    EXPECT_FALSE(lane(id).in_intersection) << id;
    EXPECT_FALSE(lane(id).has_traffic_control) << id;
    EXPECT_EQ(lane(id).turn, TurnDirection::none) << id;
  }
}

TEST_F(SmallSumoNet, NeighboursSkipDroppedLanes) {
  EXPECT_EQ(lane("in_1").left_neighbour, graph.find("in_2"));
  EXPECT_FALSE(lane("in_1").right_neighbour.has_value());  // in_0 is a sidewalk
  EXPECT_EQ(lane("in_2").right_neighbour, graph.find("in_1"));
  EXPECT_FALSE(lane("in_2").left_neighbour.has_value());
  EXPECT_FALSE(lane("north_0").left_neighbour.has_value());  // north_1 is for bikes
  EXPECT_TRUE(graph.validate().empty()) << ::testing::PrintToString(graph.validate());
}

TEST_F(SmallSumoNet, GeometryAndWidth) {
  const Lane& in1 = lane("in_1");
  ASSERT_EQ(in1.centerline.size(), 2u);
  EXPECT_EQ(in1.centerline[0], geometry::Point(-100.0, -4.8));
  EXPECT_EQ(in1.centerline[1], geometry::Point(-10.0, -4.8));
  EXPECT_DOUBLE_EQ(in1.length_m(), 90.0);
  EXPECT_DOUBLE_EQ(in1.width_m, 3.2);  // SUMO's default
  EXPECT_DOUBLE_EQ(lane("in_2").width_m, 3.0);
  EXPECT_EQ(lane(":J_2_0").centerline.size(), 4u);
}

TEST_F(SmallSumoNet, ReadMapDetectsSumo) {
  const LoadedMap loaded = read_map(kSmallNet);
  EXPECT_EQ(loaded.format, MapFormat::sumo_net);
  EXPECT_EQ(loaded.city, "");
  EXPECT_EQ(loaded.graph.size(), graph.size());
}

// A minimal network around the element under test; `lane_attributes` go on the lane of edge "a".
std::string one_edge_net(const std::string& lane_attributes, const std::string& extra = "") {
  return "<net>\n"
         "  <edge id=\"a\">\n"
         "    <lane id=\"a_0\" index=\"0\" " +
         lane_attributes +
         "/>\n"
         "  </edge>\n"
         "  <edge id=\"b\">\n"
         "    <lane id=\"b_0\" index=\"0\" shape=\"10,0 20,0\"/>\n"
         "  </edge>\n" +
         extra + "</net>\n";
}

TEST(SumoReaderErrors, BadShapeNumbersNameFileLineAndLane) {
  for (const char* shape : {"0,0 nan,1", "0,0 10,inf", "0,0 1e999,0", "0,0 10,x", "0,0 10", "0,0 10,0,zz"}) {
    EXPECT_THAT([&] { parse_sumo_net(one_edge_net(std::string("shape=\"") + shape + "\""), "bad.net.xml"); },
                ThrowsMessage<InputError>(AllOf(HasSubstr("bad.net.xml:3:"), HasSubstr("lane a_0"))))
        << shape;
  }
}

TEST(SumoReaderErrors, LineNumbersSurviveWindowsLineEndings) {
  std::string text;
  for (const char c : one_edge_net("shape=\"0,0 10,zz\"")) {
    if (c == '\n') text += '\r';
    text += c;
  }
  EXPECT_THAT([&] { parse_sumo_net(text, "crlf.net.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("crlf.net.xml:3:"), HasSubstr("bad shape point \"10,zz\""))));
}

TEST(SumoReaderErrors, NetworkWithoutCarLanesIsAnError) {
  const std::string footpath =
      "<net>\n  <edge id=\"p\">\n    <lane id=\"p_0\" index=\"0\" allow=\"pedestrian\" shape=\"0,0 1,0\"/>\n"
      "  </edge>\n</net>\n";
  EXPECT_THAT([&] { parse_sumo_net(footpath, "walk.net.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("walk.net.xml"), HasSubstr("no lanes for cars"))));
}

TEST(SumoReaderErrors, BadWidthAndMissingAttributes) {
  EXPECT_THAT([] { parse_sumo_net(one_edge_net("shape=\"0,0 10,0\" width=\"wide\""), "w.net.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("w.net.xml:3:"), HasSubstr("width"))));
  EXPECT_THAT([] { parse_sumo_net(one_edge_net("shape=\"0,0 10,0\" width=\"-1\""), "w.net.xml"); },
              ThrowsMessage<InputError>(HasSubstr("width must be positive")));
  EXPECT_THAT([] { parse_sumo_net(one_edge_net(""), "s.net.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("s.net.xml:3:"), HasSubstr("'shape'"))));
  EXPECT_THAT([] { parse_sumo_net(one_edge_net("shape=\"5,5 5,5\""), "d.net.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("d.net.xml:3:"), HasSubstr("two distinct points"))));
}

TEST(SumoReaderErrors, DuplicateLaneId) {
  const std::string text = one_edge_net(
      "shape=\"0,0 10,0\"", "  <edge id=\"c\">\n    <lane id=\"a_0\" index=\"0\" shape=\"0,0 1,0\"/>\n  </edge>\n");
  EXPECT_THAT([&] { parse_sumo_net(text, "dup.net.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("dup.net.xml:9:"), HasSubstr("a_0"), HasSubstr("duplicate"))));
}

TEST(SumoReaderErrors, ConnectionsToLanesThatDoNotExist) {
  const auto with_connection = [](const std::string& connection) {
    return one_edge_net("shape=\"0,0 10,0\"", "  " + connection + "\n");
  };
  EXPECT_THAT(
      [&] {
        parse_sumo_net(with_connection(R"(<connection from="a" to="zz" fromLane="0" toLane="0" dir="s"/>)"),
                       "c.net.xml");
      },
      ThrowsMessage<InputError>(AllOf(HasSubstr("c.net.xml:8:"), HasSubstr("unknown edge zz"))));
  EXPECT_THAT(
      [&] {
        parse_sumo_net(with_connection(R"(<connection from="a" to="b" fromLane="0" toLane="3" dir="s"/>)"),
                       "c.net.xml");
      },
      ThrowsMessage<InputError>(AllOf(HasSubstr("c.net.xml:8:"), HasSubstr("edge b has no lane 3"))));
  EXPECT_THAT(
      [&] {
        parse_sumo_net(with_connection(R"(<connection from="a" to="b" fromLane="0" toLane="0" via=":x_0_0" dir="s"/>)"),
                       "c.net.xml");
      },
      ThrowsMessage<InputError>(AllOf(HasSubstr("c.net.xml:8:"), HasSubstr("unknown via lane :x_0_0"))));
  EXPECT_THAT(
      [&] {
        parse_sumo_net(with_connection(R"(<connection from="a" to="b" fromLane="one" toLane="0" dir="s"/>)"),
                       "c.net.xml");
      },
      ThrowsMessage<InputError>(AllOf(HasSubstr("c.net.xml:8:"), HasSubstr("fromLane=\"one\""))));
  EXPECT_THAT(
      [&] {
        parse_sumo_net(with_connection(R"(<connection from="a" to="b" fromLane="0" toLane="0" dir="q"/>)"),
                       "c.net.xml");
      },
      ThrowsMessage<InputError>(AllOf(HasSubstr("c.net.xml:8:"), HasSubstr("unknown dir"))));
  // A valid direct connection links the two lanes.
  const LaneGraph graph =
      parse_sumo_net(with_connection(R"(<connection from="a" to="b" fromLane="0" toLane="0" dir="s"/>)"), "ok.net.xml");
  EXPECT_EQ(graph.relation(*graph.find("a_0"), *graph.find("b_0")), Relation::successor);
}

TEST(SumoReaderErrors, BrokenDocuments) {
  EXPECT_THAT([] { parse_sumo_net("", "empty.net.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("empty.net.xml:1:"), HasSubstr("invalid XML"))));
  const std::string truncated = read_file(kSmallNet).substr(0, 2000);
  EXPECT_THAT([&] { parse_sumo_net(truncated, "cut.net.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("cut.net.xml:"), HasSubstr("invalid XML"))));
  EXPECT_THAT([] { parse_sumo_net("<?xml version=\"1.0\"?>\n<ArgoverseVectorMap/>\n", "av1.xml"); },
              ThrowsMessage<InputError>(
                  AllOf(HasSubstr("av1.xml:2:"), HasSubstr("root element <ArgoverseVectorMap> is not <net>"))));
  EXPECT_THAT([] { parse_sumo_net("<net><edge id=\"a\" function=\"teleport\"/></net>", "f.net.xml"); },
              ThrowsMessage<InputError>(HasSubstr("unknown function")));
  EXPECT_THROW(read_sumo_net("/nonexistent/dir/x.net.xml"), IoError);
}

TEST(SumoReader, ZeroLengthInternalLaneIsBypassed) {
  const std::string text =
      one_edge_net("shape=\"0,0 10,0\"",
                   "  <edge id=\":j_0\" function=\"internal\">\n"
                   "    <lane id=\":j_0_0\" index=\"0\" shape=\"10,0 10,0\"/>\n"
                   "  </edge>\n"
                   "  <connection from=\"a\" to=\"b\" fromLane=\"0\" toLane=\"0\" via=\":j_0_0\" dir=\"s\"/>\n"
                   "  <connection from=\":j_0\" to=\"b\" fromLane=\"0\" toLane=\"0\" dir=\"s\"/>\n");
  const LaneGraph graph = parse_sumo_net(text, "zero.net.xml");
  EXPECT_EQ(graph.size(), 2u);
  EXPECT_EQ(graph.relation(*graph.find("a_0"), *graph.find("b_0")), Relation::successor);
}

// ---- Networks generated by netgenerate at test time, checked against the XML parsed here with pugixml. ----

std::filesystem::path scratch_dir() {
  static const test::ScratchDir dir("map_readers");  // removed when the test program exits
  return dir.path();
}

// Runs netgenerate for a 3x3 grid of 2-lane roads with turnarounds; returns the network path.
std::filesystem::path generate_grid(const std::string& name, const std::string& extra_options) {
  const std::filesystem::path out = scratch_dir() / name;
  const std::string command = "SUMO_HOME=/usr/share/sumo '" + std::string(ACTSEQ_NETGENERATE) +
                              "' --grid --grid.number 3 --grid.length 100 --default.lanenumber 2 "
                              "--no-turnarounds false " +
                              extra_options + " -o '" + out.string() + "' > '" + out.string() + ".log' 2>&1";
  const int rc = std::system(command.c_str());
  if (rc != 0) ADD_FAILURE() << "netgenerate failed: " << command << "\n" << read_file(out.string() + ".log");
  return out;
}

struct IndependentCount {
  std::size_t normal = 0;
  std::size_t internal = 0;
};

bool pedestrian_only(const pugi::xml_node& lane) {
  return std::string(lane.attribute("allow").value()) == "pedestrian";
}

IndependentCount count_car_lanes(const pugi::xml_document& doc) {
  IndependentCount count;
  for (const pugi::xml_node edge : doc.child("net").children("edge")) {
    const std::string function = edge.attribute("function").value();
    for (const pugi::xml_node lane : edge.children("lane")) {
      if (pedestrian_only(lane)) continue;
      if (function.empty()) ++count.normal;
      if (function == "internal") ++count.internal;
    }
  }
  return count;
}

TurnDirection expected_turn(const std::string& dir) {
  if (dir == "l" || dir == "L") return TurnDirection::left;
  if (dir == "r" || dir == "R") return TurnDirection::right;
  if (dir == "t") return TurnDirection::uturn;
  return TurnDirection::none;
}

// Every car connection of the file is a successor relation of the graph, and nothing else is.
void expect_connections_match(const pugi::xml_document& doc, const LaneGraph& graph) {
  std::set<std::pair<std::string, std::string>> expected;
  std::map<std::string, TurnDirection> via_turns;
  std::size_t uturns = 0;
  std::size_t internal_to_internal = 0;
  for (const pugi::xml_node c : doc.child("net").children("connection")) {
    const std::string from = std::string(c.attribute("from").value()) + "_" + c.attribute("fromLane").value();
    const std::string to = std::string(c.attribute("to").value()) + "_" + c.attribute("toLane").value();
    const std::string via = c.attribute("via").value();
    if (!graph.find(from) || !graph.find(to)) continue;  // pedestrian paths
    expected.emplace(from, via.empty() ? to : via);
    if (!via.empty()) {
      via_turns[via] = expected_turn(c.attribute("dir").value());
      if (from.front() == ':') ++internal_to_internal;
      if (std::string(c.attribute("dir").value()) == "t") ++uturns;
    }
  }
  ASSERT_GT(uturns, 0u) << "the grid should have turnarounds";
  ASSERT_GT(internal_to_internal, 0u) << "the grid should have split internal lanes";
  std::set<std::pair<std::string, std::string>> actual;
  for (const Lane& l : graph.lanes())
    for (LaneIndex s : l.successors) actual.emplace(l.external_id, graph.lane(s).external_id);
  EXPECT_EQ(actual, expected);
  for (const auto& [via, turn] : via_turns) {
    const auto index = graph.find(via);
    ASSERT_TRUE(index.has_value()) << via;
    EXPECT_EQ(graph.lane(*index).turn, turn) << via;
    EXPECT_TRUE(graph.lane(*index).in_intersection) << via;
  }
}

class GeneratedGrid : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::string(ACTSEQ_NETGENERATE).empty()) GTEST_SKIP() << "netgenerate not found at configure time";
  }
};

TEST_F(GeneratedGrid, PlainGridMatchesTheFile) {
  const auto path = generate_grid("grid.net.xml", "");
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file(path.c_str()));
  const LaneGraph graph = read_sumo_net(path);
  const IndependentCount count = count_car_lanes(doc);
  ASSERT_GT(count.internal, 0u);
  const auto internal = static_cast<std::size_t>(
      std::count_if(graph.lanes().begin(), graph.lanes().end(), [](const Lane& l) { return l.in_intersection; }));
  EXPECT_EQ(graph.size() - internal, count.normal);
  EXPECT_EQ(internal, count.internal);
  expect_connections_match(doc, graph);

  // Known pieces of netgenerate's naming: A0A1 runs from A0 (0,0) north to A1 (0,100), two lanes.
  EXPECT_EQ(graph.lane(*graph.find("A0A1_0")).left_neighbour, graph.find("A0A1_1"));
  EXPECT_EQ(graph.lane(*graph.find("A0A1_1")).right_neighbour, graph.find("A0A1_0"));
  EXPECT_EQ(graph.relation(*graph.find("A0A1_1"), *graph.find(":A1_10_0")), Relation::successor);
  EXPECT_EQ(graph.lane(*graph.find(":A1_10_0")).turn, TurnDirection::uturn);  // dir="t"
  EXPECT_EQ(graph.lane(*graph.find(":A1_13_0")).turn, TurnDirection::uturn);  // its second piece
  EXPECT_EQ(graph.lane(*graph.find(":A0_0_0")).turn, TurnDirection::left);
  EXPECT_EQ(graph.lane(*graph.find(":A0_2_0")).turn, TurnDirection::right);
  EXPECT_FALSE(graph.lane(*graph.find(":A0_0_0")).has_traffic_control);  // priority junctions
  EXPECT_THAT(graph.validate(), ::testing::Each(::testing::Not(HasSubstr("neighbour"))));

  // Lanes of one internal edge (":A1_10_0", ":A1_10_1") are parallel: neighbours, as on normal edges.
  std::size_t internal_pairs = 0;
  for (const Lane& l : graph.lanes()) {
    const auto underscore = l.external_id.rfind('_');
    if (!l.in_intersection || l.external_id.substr(underscore + 1) == "0") continue;
    const int index = std::stoi(l.external_id.substr(underscore + 1));
    const auto right = graph.find(l.external_id.substr(0, underscore + 1) + std::to_string(index - 1));
    if (!right) continue;
    ++internal_pairs;
    EXPECT_EQ(l.right_neighbour, right) << l.external_id;
    EXPECT_EQ(graph.lane(*right).left_neighbour, l.index) << l.external_id;
  }
  EXPECT_GT(internal_pairs, 0u) << "the grid should have internal edges of two lanes";
}

TEST_F(GeneratedGrid, TrafficLightsAndSidewalks) {
  const auto path =
      generate_grid("grid_tl.net.xml", "--default-junction-type traffic_light --sidewalks.guess --crossings.guess");
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file(path.c_str()));
  const LaneGraph graph = read_sumo_net(path);
  const IndependentCount count = count_car_lanes(doc);
  EXPECT_EQ(graph.size(), count.normal + count.internal);
  expect_connections_match(doc, graph);
  for (const Lane& l : graph.lanes()) {
    EXPECT_EQ(l.in_intersection, l.has_traffic_control) << l.external_id;  // every junction has a light
    EXPECT_EQ(l.external_id.find("_c"), std::string::npos) << "crossing kept: " << l.external_id;
    EXPECT_EQ(l.external_id.find("_w"), std::string::npos) << "walking area kept: " << l.external_id;
  }
  // Lane 0 of every road is now a sidewalk: lane 1 has no right neighbour, lane 2 is its left one.
  EXPECT_FALSE(graph.find("A0A1_0").has_value());
  EXPECT_FALSE(graph.lane(*graph.find("A0A1_1")).right_neighbour.has_value());
  EXPECT_EQ(graph.lane(*graph.find("A0A1_1")).left_neighbour, graph.find("A0A1_2"));
}

}  // namespace
}  // namespace actseq::map
