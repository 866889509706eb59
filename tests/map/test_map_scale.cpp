// Big inputs: every reader refuses a file over the input size limit before reading it, an endless device stops at
// the limit, and the spatial index of a generated SUMO grid answers exactly what a brute-force scan answers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>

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
