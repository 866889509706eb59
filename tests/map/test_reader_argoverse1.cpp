// Argoverse 1 vector-map XML: the reader on a hand-written map and broken files, and the writer's round trip.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/test/map_builders.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::map {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const std::filesystem::path kAv1Map =
    std::filesystem::path(TEST_DATA_DIR) / "maps" / "pruned_argoverse_PIT_99999_vector_map.xml";

// tests/fixtures/maps/pruned_argoverse_PIT_99999_vector_map.xml (x to the right, y up):
//
//                      301 ^ (x=1.75)
//                          |
//   101 ==========> 201 (LEFT, traffic control)
//   100 ==========> 200 (straight, traffic control) ======> 300
//          (y=0)      |
//                     202 (RIGHT, no traffic control)
//                          |
//                      302 v (x=-1.75)
// 100 and 101 are neighbours (101 on the left). x from -50 to -10 for 100/101, the box is |x| <= 10.
class Argoverse1Fixture : public ::testing::Test {
 protected:
  LaneGraph graph = read_argoverse1_xml(kAv1Map);
  const Lane& lane(const char* id) const { return graph.lane(*graph.find(id)); }
  std::set<std::string> ids(const std::vector<LaneIndex>& lanes) const {
    std::set<std::string> out;
    for (LaneIndex i : lanes) out.insert(graph.lane(i).external_id);
    return out;
  }
};

TEST_F(Argoverse1Fixture, LanesTopologyAndAttributes) {
  ASSERT_EQ(graph.size(), 8u);
  EXPECT_EQ(ids(lane("100").successors), (std::set<std::string>{"200", "202"}));
  EXPECT_EQ(ids(lane("101").successors), (std::set<std::string>{"201"}));
  EXPECT_EQ(ids(lane("200").predecessors), (std::set<std::string>{"100"}));
  EXPECT_EQ(ids(lane("301").predecessors), (std::set<std::string>{"201"}));  // from 201's successor tag
  EXPECT_EQ(lane("100").left_neighbour, graph.find("101"));
  EXPECT_EQ(lane("101").right_neighbour, graph.find("100"));
  EXPECT_FALSE(lane("100").right_neighbour.has_value());
  EXPECT_EQ(lane("200").turn, TurnDirection::none);
  EXPECT_EQ(lane("201").turn, TurnDirection::left);
  EXPECT_EQ(lane("202").turn, TurnDirection::right);
  EXPECT_TRUE(lane("200").in_intersection);
  EXPECT_TRUE(lane("201").has_traffic_control);
  EXPECT_FALSE(lane("202").has_traffic_control);
  EXPECT_FALSE(lane("300").in_intersection);
  EXPECT_TRUE(graph.validate().empty()) << ::testing::PrintToString(graph.validate());
}

TEST_F(Argoverse1Fixture, CenterlineFromNodesInOrder) {
  const Lane& l = lane("100");
  ASSERT_EQ(l.centerline.size(), 3u);
  EXPECT_EQ(l.centerline[0], geometry::Point(-50, 0));
  EXPECT_EQ(l.centerline[1], geometry::Point(-30, 0));
  EXPECT_EQ(l.centerline[2], geometry::Point(-10, 0));
  EXPECT_EQ(lane("301").centerline.back(), geometry::Point(1.75, 50));  // node listed after the way
  EXPECT_DOUBLE_EQ(l.width_m, MapReadOptions{}.default_width_m);
  MapReadOptions narrow;
  narrow.default_width_m = 3.0;
  EXPECT_DOUBLE_EQ(read_argoverse1_xml(kAv1Map, narrow).lane(LaneIndex(0)).width_m, 3.0);
}

TEST_F(Argoverse1Fixture, ReadMapFindsFormatAndCity) {
  const LoadedMap loaded = read_map(kAv1Map);
  EXPECT_EQ(loaded.format, MapFormat::argoverse1);
  EXPECT_EQ(loaded.city, "PIT");
  EXPECT_EQ(loaded.graph.size(), graph.size());
}

// Two nodes and one way per test, the way's content given; line 5 is the way's first child.
std::string one_way_map(const std::string& node_x, const std::string& way_children, const std::string& extra = "") {
  return "<ArgoverseVectorMap>\n"
         "  <node id=\"1\" x=\"" +
         node_x +
         "\" y=\"0\" />\n"
         "  <node id=\"2\" x=\"10\" y=\"0\" />\n"
         "  <way lane_id=\"7\">\n" +
         way_children + "  </way>\n" + extra + "</ArgoverseVectorMap>\n";
}
const std::string kNodes = "    <nd ref=\"1\" />\n    <nd ref=\"2\" />\n";

TEST(Argoverse1ReaderErrors, BadNumbersNameFileLineAndNode) {
  for (const char* x : {"nan", "NaN", "inf", "-inf", "1e999", "1.0.0", "twelve", ""}) {
    EXPECT_THAT([&] { parse_argoverse1_xml(one_way_map(x, kNodes), "n.xml"); },
                ThrowsMessage<InputError>(AllOf(HasSubstr("n.xml:2:"), HasSubstr("node 1"), HasSubstr("x="))))
        << x;
  }
  EXPECT_THAT([] { parse_argoverse1_xml("<ArgoverseVectorMap>\n<way lane_id=\"7a\"/></ArgoverseVectorMap>", "w.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("w.xml:2:"), HasSubstr("lane_id=\"7a\" is not an integer"))));
}

TEST(Argoverse1ReaderErrors, MissingNodeReference) {
  EXPECT_THAT(
      [] { parse_argoverse1_xml(one_way_map("0", "    <nd ref=\"1\" />\n    <nd ref=\"99\" />\n"), "m.xml"); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("m.xml:6:"), HasSubstr("way 7"), HasSubstr("unknown node 99"))));
}

TEST(Argoverse1ReaderErrors, UnknownSuccessorIsAnErrorWithItsLine) {
  const std::string text = one_way_map("0", kNodes + "    <tag k=\"successor\" v=\"8\" />\n");
  EXPECT_THAT([&] { parse_argoverse1_xml(text, "s.xml"); },
              ThrowsMessage<InputError>(
                  AllOf(HasSubstr("s.xml:7:"), HasSubstr("way 7"), HasSubstr("unknown successor lane id 8"))));
  // With the lenient policy the reference is dropped and reported as a warning instead.
  MapReadOptions lenient;
  lenient.build.unknown_references = UnknownReferences::drop_with_warning;
  const LaneGraph graph = parse_argoverse1_xml(text, "s.xml", lenient);
  EXPECT_TRUE(graph.lane(LaneIndex(0)).successors.empty());
  EXPECT_THAT(graph.build_warnings(), ::testing::ElementsAre(HasSubstr("unknown successor id 8")));
}

TEST(Argoverse1ReaderErrors, UnknownNeighbourIsAnError) {
  const std::string text = one_way_map("0", kNodes + "    <tag k=\"l_neighbor_id\" v=\"55\" />\n");
  EXPECT_THAT([&] { parse_argoverse1_xml(text, "l.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("l.xml:7:"), HasSubstr("unknown left neighbour lane id 55"))));
}

TEST(Argoverse1ReaderErrors, DuplicateIds) {
  const std::string second_way = "  <way lane_id=\"7\">\n" + kNodes + "  </way>\n";
  EXPECT_THAT([&] { parse_argoverse1_xml(one_way_map("0", kNodes, second_way), "d.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("d.xml:8:"), HasSubstr("way 7: duplicate lane id"))));
  const std::string text =
      "<ArgoverseVectorMap>\n<node id=\"1\" x=\"0\" y=\"0\"/>\n<node id=\"1\" x=\"1\" y=\"0\"/>\n</ArgoverseVectorMap>";
  EXPECT_THAT([&] { parse_argoverse1_xml(text, "d.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("d.xml:3:"), HasSubstr("node 1: duplicate node id"))));
}

TEST(Argoverse1ReaderErrors, BadTagValues) {
  EXPECT_THAT(
      [] {
        parse_argoverse1_xml(one_way_map("0", kNodes + "    <tag k=\"turn_direction\" v=\"UTURN\" />\n"), "t.xml");
      },
      ThrowsMessage<InputError>(AllOf(HasSubstr("t.xml:7:"), HasSubstr("turn_direction \"UTURN\""))));
  EXPECT_THAT(
      [] { parse_argoverse1_xml(one_way_map("0", kNodes + "    <tag k=\"is_intersection\" v=\"yes\" />\n"), "t.xml"); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("t.xml:7:"), HasSubstr("neither True nor False"))));
  EXPECT_THAT(
      [] { parse_argoverse1_xml(one_way_map("0", kNodes + "    <tag k=\"successor\" v=\"None\" />\n"), "t.xml"); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("t.xml:7:"), HasSubstr("not a lane id"))));
  EXPECT_THAT([] { parse_argoverse1_xml(one_way_map("0", "    <nd ref=\"1\" />\n"), "t.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("t.xml:4:"), HasSubstr("at least two"))));
}

TEST(Argoverse1ReaderErrors, BrokenDocuments) {
  EXPECT_THAT([] { parse_argoverse1_xml("", "e.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("e.xml:1:"), HasSubstr("invalid XML"))));
  const std::string full = read_file(kAv1Map);
  EXPECT_THAT([&] { parse_argoverse1_xml(full.substr(0, full.size() / 2), "half.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("half.xml:"), HasSubstr("invalid XML"))));
  EXPECT_THAT([] { parse_argoverse1_xml("<ArgoverseVectorMap>\n</ArgoverseVectorMap>", "nothing.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("nothing.xml"), HasSubstr("no <way> lanes"))));
  EXPECT_THAT([] { parse_argoverse1_xml("<net>\n</net>", "net.xml"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("net.xml:1:"), HasSubstr("not <ArgoverseVectorMap>"))));
}

// ---- Writer ----

// Expects `read` (read back from the AV1 text) to have the same lanes as `original`, under the id mapping.
void expect_same_graph(const LaneGraph& original, const LaneGraph& read, const std::vector<std::string>& written_ids) {
  ASSERT_EQ(read.size(), original.size());
  ASSERT_EQ(written_ids.size(), original.size());
  const auto mapped = [&](const std::vector<LaneIndex>& lanes) {
    std::set<std::string> out;
    for (LaneIndex i : lanes) out.insert(written_ids[i.value()]);
    return out;
  };
  const auto names = [&](const std::vector<LaneIndex>& lanes) {
    std::set<std::string> out;
    for (LaneIndex i : lanes) out.insert(read.lane(i).external_id);
    return out;
  };
  const auto mapped_neighbour = [&](const std::optional<LaneIndex>& n) {
    return n ? std::optional<std::string>(written_ids[n->value()]) : std::nullopt;
  };
  const auto read_neighbour = [&](const std::optional<LaneIndex>& n) {
    return n ? std::optional<std::string>(read.lane(*n).external_id) : std::nullopt;
  };
  for (const Lane& a : original.lanes()) {
    const auto index = read.find(written_ids[a.index.value()]);
    ASSERT_TRUE(index.has_value()) << a.external_id;
    const Lane& b = read.lane(*index);
    EXPECT_EQ(names(b.successors), mapped(a.successors)) << a.external_id;
    EXPECT_EQ(names(b.predecessors), mapped(a.predecessors)) << a.external_id;
    EXPECT_EQ(read_neighbour(b.left_neighbour), mapped_neighbour(a.left_neighbour)) << a.external_id;
    EXPECT_EQ(read_neighbour(b.right_neighbour), mapped_neighbour(a.right_neighbour)) << a.external_id;
    const TurnDirection expected_turn = a.turn == TurnDirection::uturn ? TurnDirection::none : a.turn;
    EXPECT_EQ(b.turn, expected_turn) << a.external_id;
    EXPECT_EQ(b.in_intersection, a.in_intersection) << a.external_id;
    EXPECT_EQ(b.has_traffic_control, a.has_traffic_control) << a.external_id;
    ASSERT_EQ(b.centerline.size(), a.centerline.size()) << a.external_id;
    for (std::size_t k = 0; k < a.centerline.size(); ++k)
      EXPECT_LT((b.centerline[k] - a.centerline[k]).norm(), 1e-6) << a.external_id << " point " << k;
  }
}

TEST(Argoverse1Writer, IntersectionRoundTripKeepsTopologyTurnsAndGeometry) {
  const LaneGraph original = test::four_way_intersection(/*with_uturns=*/true, /*rotation_rad=*/0.3);
  std::vector<std::string> written_ids;
  const std::string xml = format_argoverse1_xml(original, &written_ids);
  // Names like "W>N" are not Argoverse ids: all are renumbered from 1 in lane-index order.
  for (std::size_t i = 0; i < written_ids.size(); ++i) EXPECT_EQ(written_ids[i], std::to_string(i + 1));
  EXPECT_THAT(xml, HasSubstr("<node id=\"1\" "));
  const LaneGraph read = parse_argoverse1_xml(xml, "round-trip.xml");
  expect_same_graph(original, read, written_ids);
  // The u-turn lanes come back as NONE: AV1 has no u-turn.
  EXPECT_EQ(read.lane(*read.find(written_ids[original.find("W>W")->value()])).turn, TurnDirection::none);
}

TEST(Argoverse1Writer, CorridorRoundTripKeepsNeighbours) {
  const LaneGraph original = test::three_lane_corridor(1.0);
  std::vector<std::string> written_ids;
  const LaneGraph read = parse_argoverse1_xml(format_argoverse1_xml(original, &written_ids), "corridor.xml");
  expect_same_graph(original, read, written_ids);
}

TEST(Argoverse1Writer, KeepsIntegerIdsAndRenumbersTheRest) {
  LaneGraphBuilder builder;
  const auto add = [&](const char* id, double y) {
    LaneSpec spec;
    spec.external_id = id;
    spec.centerline = {{0, y}, {10, y}};
    builder.add(std::move(spec));
  };
  add("7", 0);
  add("x", 5);
  add("007", 10);  // not written as "007": would read back as 7
  add("3", 15);
  const LaneGraph graph = std::move(builder).build();
  std::vector<std::string> ids;
  format_argoverse1_xml(graph, &ids);
  EXPECT_EQ(ids, (std::vector<std::string>{"7", "8", "9", "3"}));
}

TEST(Argoverse1Writer, WritesTheFileAtomicallyAndReadsBack) {
  const test::ScratchDir scratch("av1_writer");
  const auto dir = scratch / "maps";  // not there yet: the writer creates it
  const auto path = dir / "pruned_argoverse_MIA_1_vector_map.xml";
  const LaneGraph original = test::four_way_intersection();
  const auto ids = write_argoverse1_xml(original, path);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1)
      << "no temporary file left behind";
  const LoadedMap loaded = read_map(path);
  EXPECT_EQ(loaded.format, MapFormat::argoverse1);
  EXPECT_EQ(loaded.city, "MIA");
  expect_same_graph(original, loaded.graph, ids);
}

}  // namespace
}  // namespace actseq::map
