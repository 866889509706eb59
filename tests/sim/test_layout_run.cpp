// Every layout family builds with netconvert, and a short run of its shipped scenario has vehicles doing every
// maneuver class the family promises (turns at junctions; lane changes where lanes must be changed).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/sim/libsumo_simulator.hpp"
#include "actseq/sim/run.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::sim {
namespace {

const std::filesystem::path scenario_dir = ACTSEQ_SCENARIO_DIR;

// Action steps of the labelable vehicles of a 150 s run of scenarios/generated_<family>.json.
std::map<data::Action, std::size_t> maneuvers_of(const std::string& family, std::uint64_t seed) {
  const test::ScratchDir dir("layout_" + family);
  RunOptions options;
  options.seed = seed;
  options.duration_s = 150;
  options.work_dir = dir / "sumo";
  LibsumoSimulator sumo;
  const SimulationRun run =
      run_scenario(read_scenario(scenario_dir / ("generated_" + family + ".json")), options, sumo);
  EXPECT_EQ(nlohmann::json::parse(run.layout_json)["family"], family);
  EXPECT_EQ(run.teleports, 0u);
  std::map<data::Action, std::size_t> steps;
  const auto counts = run.truth.action_step_counts();
  for (const data::Action a : data::all_actions) steps[a] = counts[static_cast<std::size_t>(a)];
  return steps;
}

void expect_turns_and_lane_changes(const std::string& family) {
  for (const std::uint64_t seed : {1, 2}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    auto steps = maneuvers_of(family, seed);
    EXPECT_GT(steps[data::Action::turn_left], 0u);
    EXPECT_GT(steps[data::Action::turn_right], 0u);
    EXPECT_GT(steps[data::Action::change_left] + steps[data::Action::change_right], 0u);
  }
}

TEST(LayoutRun, PriorityJunctionTurnsAndChangesLanes) { expect_turns_and_lane_changes("priority_junction"); }
TEST(LayoutRun, SignalJunctionTurnsAndChangesLanes) { expect_turns_and_lane_changes("signal_junction"); }
TEST(LayoutRun, JunctionRowTurnsAndChangesLanes) { expect_turns_and_lane_changes("junction_row"); }
TEST(LayoutRun, JunctionLoopTurnsAndChangesLanes) { expect_turns_and_lane_changes("junction_loop"); }

// Ramps and lane drops force lane changes both ways: on-ramp traffic and dropped lanes move left, traffic for an
// off-ramp or a right-lane drop moves right.
TEST(LayoutRun, MergeRoadChangesLanesBothWays) {
  for (const std::uint64_t seed : {1, 2}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    auto steps = maneuvers_of("merge_road", seed);
    EXPECT_GT(steps[data::Action::change_left], 0u);
    EXPECT_GT(steps[data::Action::change_right], 0u);
  }
}

// `actseq sim run` writes the family and what was drawn into the run's manifest (a study groups runs by it).
TEST(LayoutRun, CliRunRecordsTheLayoutInTheManifest) {
  const test::ScratchDir dir("layout_cli");
  const std::string command = std::string(ACTSEQ_BINARY) + " sim run --scenario " +
                              (scenario_dir / "generated_junction_loop.json").string() +
                              " --duration 20 --seed 4 --out " + (dir / "run").string() + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::array<char, 4096> buffer{};
  std::string output;
  while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr) output += buffer.data();
  const int status = ::pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
  const auto manifest = nlohmann::json::parse(read_file(dir / "run" / "manifest.json"));
  EXPECT_EQ(manifest["scenario"], "generated_junction_loop");
  EXPECT_EQ(manifest["layout"]["family"], "junction_loop");
  EXPECT_EQ(manifest["layout"]["layout_seed"], manifest["derived_seeds"]["network"]);
  EXPECT_GE(manifest["layout"]["junctions"].size(), 3u);
  for (const char* file : {"layout.nod.xml", "layout.edg.xml", "layout.con.xml", "layout.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "run" / "sumo" / file)) << file;
}

}  // namespace
}  // namespace actseq::sim
