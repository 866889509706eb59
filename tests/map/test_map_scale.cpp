// Big inputs: every reader refuses a file over the input size limit before reading it, an endless device stops at
// the limit, binary data is refused from the file's head, a lane beyond the point limit is refused by every reader,
// and the spatial index of a generated SUMO grid answers exactly what a brute-force scan answers.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::map {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// A 3 GiB file of which no byte is written (sparse), so the test costs no disk and no time.
std::filesystem::path sparse_file(const test::ScratchDir& scratch, const std::string& name) {
  const auto path = scratch / name;
  write_file_atomically(path, "<net>");
  std::filesystem::resize_file(path, std::uintmax_t{3} << 30);
  return path;
}

TEST(MapInputLimit, EveryMapReaderRefusesAFileOverTheLimitNamingItsSize) {
  const test::ScratchDir scratch("map_limit");
  const auto path = sparse_file(scratch, "huge.net.xml");
  const auto started = std::chrono::steady_clock::now();
  const auto message = AllOf(HasSubstr(path.string()), HasSubstr("is 3.0 GiB (3221225472 bytes)"),
                             HasSubstr("over the 2.0 GiB limit for an input file"));
  EXPECT_THAT([&] { read_map(path); }, ::testing::ThrowsMessage<IoError>(message));
  EXPECT_THAT([&] { read_sumo_net(path); }, ::testing::ThrowsMessage<IoError>(message));
  EXPECT_THAT([&] { read_argoverse1_xml(path); }, ::testing::ThrowsMessage<IoError>(message));
  EXPECT_THAT([&] { read_argoverse2_json(path); }, ::testing::ThrowsMessage<IoError>(message));
  EXPECT_THAT([&] { detect_map_format(path); }, ::testing::ThrowsMessage<IoError>(message));
  // Refused by its size, not after reading 3 GiB of zeros.
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(5));
}

TEST(MapInputLimit, AnEndlessDeviceStopsAtTheLimit) {
  EXPECT_THAT([] { read_file("/dev/zero", std::uintmax_t{1} << 20); },
              ::testing::ThrowsMessage<IoError>(AllOf(HasSubstr("/dev/zero gave more than 1.0 MiB without ending"),
                                                      HasSubstr("over the 1.0 MiB limit"))));
}

TEST(MapInputLimit, AFileOfExactlyTheLimitIsReadWhole) {
  const test::ScratchDir scratch("map_limit_exact");
  const auto path = scratch / "ten.txt";
  write_file_atomically(path, "0123456789");
  EXPECT_EQ(read_file(path, 10), "0123456789");
  EXPECT_THAT([&] { read_file(path, 9); },
              ::testing::ThrowsMessage<IoError>(HasSubstr("is 10 bytes, over the 9 bytes limit for an input file")));
}

// Issue 24 class 5: a 2 GiB file of NUL bytes (sparse: no disk, no time) took 22-36 s and 2 GB as a map before its
// format was found unknown; the head says it is binary data.
TEST(MapInputLimit, BinaryDataIsRefusedFromTheFilesHead) {
  const test::ScratchDir scratch("map_nul");
  const auto nul = scratch / "nul.csv";
  write_file_atomically(nul, "");
  std::filesystem::resize_file(nul, kMaxInputFileBytes);  // the largest file read_file takes
  const auto started = std::chrono::steady_clock::now();
  const auto binary = ::testing::ThrowsMessage<InputError>(
      AllOf(HasSubstr(nul.string()), HasSubstr("a NUL byte at byte 0: binary data, not a map")));
  EXPECT_THAT([&] { read_map(nul); }, binary);
  EXPECT_THAT([&] { detect_map_format(nul); }, binary);
  EXPECT_THAT([&] { read_sumo_net(nul); }, binary);
  EXPECT_THAT([&] { read_argoverse1_xml(nul); }, binary);
  EXPECT_THAT([&] { read_argoverse2_json(nul); }, binary);
  // A plausible start does not hide the binary rest within the head.
  const auto xml_then_nul = scratch / "map.net.xml";
  write_file_atomically(xml_then_nul, "<net>");
  std::filesystem::resize_file(xml_then_nul, std::uintmax_t{1} << 30);
  EXPECT_THAT([&] { read_map(xml_then_nul); }, ::testing::ThrowsMessage<InputError>(HasSubstr("a NUL byte at byte 5")));
  // Text that starts neither XML nor JSON is refused without reading the rest (the message detect_map_format gives).
  const auto text = scratch / "tracks.csv";
  write_file_atomically(text, "TIMESTAMP,TRACK_ID\n" + std::string(std::size_t{8} << 20, '1'));
  EXPECT_THAT([&] { read_map(text); }, ::testing::ThrowsMessage<InputError>(HasSubstr("unknown map format")));
  const auto blank = scratch / "blank.json";
  write_file_atomically(blank, std::string(std::size_t{1} << 20, ' '));
  EXPECT_THAT([&] { read_map(blank); }, ::testing::ThrowsMessage<InputError>(HasSubstr("64 KiB of white space")));
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(5));
}

// One lane of `points` points in each format (x = 0.01 m steps along a straight road).
std::string sumo_lane(std::size_t points) {
  std::string shape;
  for (std::size_t i = 0; i < points; ++i)
    shape += fmt::format("{}{:.2f},0", i ? " " : "", 0.01 * static_cast<double>(i));
  return fmt::format(
      "<net version=\"1.9\">\n  <edge id=\"e\"><lane id=\"e_0\" index=\"0\" speed=\"13\" length=\"1\" "
      "shape=\"{}\"/></edge>\n</net>\n",
      shape);
}
std::string argoverse1_lane(std::size_t points) {
  std::string nodes, refs;
  for (std::size_t i = 1; i <= points; ++i) {
    nodes += fmt::format("<node id=\"{}\" x=\"{:.2f}\" y=\"0\" />\n", i, 0.01 * static_cast<double>(i));
    refs += fmt::format("<nd ref=\"{}\" />\n", i);
  }
  return fmt::format("<ArgoverseVectorMap>\n{}<way lane_id=\"7\">\n{}</way>\n</ArgoverseVectorMap>\n", nodes, refs);
}
std::string argoverse2_lane(std::size_t points) {
  const auto boundary = [&](double y) {
    std::string out;
    for (std::size_t i = 0; i < points; ++i)
      out += fmt::format(R"({}{{"x":{:.2f},"y":{},"z":0}})", i ? "," : "", 0.01 * static_cast<double>(i), y);
    return "[" + out + "]";
  };
  return fmt::format(
      R"({{"lane_segments":{{"7":{{"id":7,"is_intersection":false,"lane_type":"VEHICLE","left_lane_boundary":{},)"
      R"("right_lane_boundary":{},"successors":[],"predecessors":[]}}}}}})",
      boundary(1.75), boundary(-1.75));
}

// Issue 24 class 5: projecting onto a lane walks all its points, so one lane of a million points made `label` take
// 11 s (linear, without bound). Every reader refuses a lane beyond BuildOptions::max_lane_points (10,000), naming
// the file, the lane and (XML) the line; a lane of exactly the limit is read.
TEST(MapLanePointLimit, EveryReaderRefusesALaneBeyondTheLimitNamingIt) {
  const std::size_t limit = BuildOptions{}.max_lane_points;
  ASSERT_EQ(limit, 10'000U);
  EXPECT_EQ(parse_sumo_net(sumo_lane(limit), "s.net.xml").lane(LaneIndex(0)).centerline.size(), limit);
  EXPECT_EQ(parse_argoverse1_xml(argoverse1_lane(limit), "a1.xml").lane(LaneIndex(0)).centerline.size(), limit);
  EXPECT_EQ(parse_argoverse2_json(argoverse2_lane(limit), "a2.json").size(), 1U);
  EXPECT_THAT([&] { parse_sumo_net(sumo_lane(limit + 1), "s.net.xml"); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("s.net.xml:2: lane e_0: shape of 10001 points, more than the 10000 a lane may have")));
  EXPECT_THAT(
      [&] { parse_argoverse1_xml(argoverse1_lane(limit + 1), "a1.xml"); },
      ::testing::ThrowsMessage<InputError>(HasSubstr("a1.xml:20004: way 7: more than the 10000 centerline nodes")));
  EXPECT_THAT([&] { parse_argoverse2_json(argoverse2_lane(limit + 1), "a2.json"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(
                  "a2.json: lane_segments[\"7\"].left_lane_boundary: 10001 points, more than the 10000 a lane")));
  // The builder holds the limit for any other source of lanes.
  LaneGraphBuilder builder;
  builder.add(
      LaneSpec{.external_id = "long", .centerline = std::vector<geometry::Point>(limit + 1, geometry::Point(0, 0))});
  EXPECT_THAT([&] { std::move(builder).build({}, "specs"); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("lane long: 10001 centerline points, more than the 10000 a lane may have")));
  // A caller may set another limit.
  MapReadOptions tight;
  tight.build.max_lane_points = 20;
  EXPECT_THAT([&] { parse_sumo_net(sumo_lane(21), "s.net.xml", tight); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("more than the 20 a lane may have")));
  tight.build.max_lane_points = 5;  // below the Argoverse 2 centerline's 10 points: a nonsense setting
  EXPECT_THROW(tight.validate(), ConfigError);
}

std::vector<LaneIndex> brute_force(const LaneGraph& graph, const geometry::Point& p, double r) {
  std::vector<LaneIndex> out;
  for (const Lane& lane : graph.lanes())
    for (std::size_t s = 0; s + 1 < lane.centerline.size(); ++s)
      if (geometry::squared_distance_to_segment(p, lane.centerline[s], lane.centerline[s + 1]) <= r * r) {
        out.push_back(lane.index);
        break;
      }
  return out;
}

// A netgenerate grid has long straight lanes crossing many cells and short curved junction lanes sharing one: the
// index must find exactly the lanes a scan finds, for radii inside the cell pad (one cell) and beyond it (a block).
TEST(MapScale, IndexOfAGeneratedSumoGridMatchesBruteForce) {
  if (std::string(ACTSEQ_NETGENERATE).empty()) GTEST_SKIP() << "netgenerate not found at configure time";
  const test::ScratchDir scratch("map_scale_grid");
  const auto net = scratch / "grid4.net.xml";
  const std::string command = "SUMO_HOME=/usr/share/sumo '" + std::string(ACTSEQ_NETGENERATE) +
                              "' --grid --grid.number 4 --default.lanenumber 2 --no-turnarounds --seed 1 -o '" +
                              net.string() + "' > '" + net.string() + ".log' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const LaneGraph graph = read_sumo_net(net);
  ASSERT_GT(graph.size(), 100u);
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::size_t> pick(0, graph.size() - 1);
  std::uniform_real_distribution<double> offset(-10, 10);
  std::vector<LaneIndex> found;
  for (int i = 0; i < 3000; ++i) {
    const Lane& lane = graph.lanes()[pick(rng)];
    const geometry::Point p = lane.centerline[static_cast<std::size_t>(i) % lane.centerline.size()] +
                              geometry::Point(offset(rng), offset(rng));
    for (const double r : {0.5, 3.0, 5.0, 7.0, 7.5, 12.0}) {
      graph.lanes_within(p, r, found);
      ASSERT_EQ(found, brute_force(graph, p, r)) << "at " << p.transpose() << " r=" << r;
    }
  }
}

}  // namespace
}  // namespace actseq::map
