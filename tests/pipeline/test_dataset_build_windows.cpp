// One candidate window -> a sample: labels from the window alone, inputs from the observed part only, neighbours
// by radius; and the SUMO mining rule. Map and scenes: dataset_build_fixtures.hpp (three-lane corridor).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "actseq/data/argoverse_csv.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/pipeline/dataset_build.hpp"
#include "actseq/test/map_builders.hpp"
#include "dataset_build_fixtures.hpp"

namespace actseq::pipeline {
namespace {

using data::Action;

class WindowSamplerTest : public ::testing::Test {
 protected:
  map::LaneGraph graph = test::three_lane_corridor();
  SampleParams params;
};

bool has(const std::vector<Action>& labels, Action a) {
  return std::find(labels.begin(), labels.end(), a) != labels.end();
}

const data::AgentHistory* agent(const data::Sample& s, const std::string& id) {
  for (const auto& a : s.agents)
    if (a.id == id) return &a;
  return nullptr;
}

TEST_F(WindowSamplerTest, LaneChangeInTheFutureIsLabeledAndKeptAsManeuver) {
  const data::Scene scene = test::corridor_scene(10, true);
  const WindowSampler sampler(graph, scene, "s", "m.xml", params);
  const auto t0s = sampler.candidates(0);
  ASSERT_EQ(t0s.size(), 1u);  // a 5 s track holds exactly one window, at its 20th sample
  EXPECT_NEAR(t0s[0], 101.9, 1e-9);
  const LabeledWindow window = sampler.label(0, t0s[0]);
  ASSERT_FALSE(window.excluded) << *window.excluded;
  ASSERT_EQ(window.future_labels.size(), 30u);
  EXPECT_TRUE(has(window.future_labels, Action::change_left));
  EXPECT_TRUE(window.has_maneuver);

  const data::Sample sample = sampler.assemble(window, std::nullopt);
  EXPECT_EQ(sample.scene, "s");
  EXPECT_EQ(sample.target_id, "agent");
  EXPECT_EQ(sample.future_labels, window.future_labels);
  EXPECT_EQ(sample.future_positions.size(), 30u);
  // Origin = the target at t0; its last observed state is there and it moves at about 10 m/s along +x.
  const data::AgentHistory& target = sample.target_agent();
  ASSERT_TRUE(target.observed.back());
  EXPECT_NEAR(target.observed.back()->x_m, 0, 0.2);
  EXPECT_NEAR(target.observed.back()->vx_mps, 10, 0.5);
  EXPECT_NEAR(sample.future_positions.back().y_m, 3.5, 0.05);  // it ends on the left lane
}

TEST_F(WindowSamplerTest, InputsDoNotDependOnTheFuture) {
  const data::Scene straight = test::corridor_scene(10, false);
  data::Scene swerving = straight;
  for (auto& s : swerving.tracks[0].samples)
    if (s.t_s > 101.95) s.y_m += 3.5 * std::min(1.0, (s.t_s - 101.95) / 2.0);  // same past, other future
  const WindowSampler a(graph, straight, "s", "m.xml", params);
  const WindowSampler b(graph, swerving, "s", "m.xml", params);
  const data::Sample sa = a.assemble(a.label(0, 101.9), std::nullopt);
  const data::Sample sb = b.assemble(b.label(0, 101.9), std::nullopt);
  EXPECT_EQ(sa.agents, sb.agents);  // every smoothed input state is identical
  EXPECT_NE(sa.future_labels, sb.future_labels);
}

TEST_F(WindowSamplerTest, NeighboursAreKeptByRadius) {
  const data::Scene scene = test::corridor_scene(10, false);
  {
    const WindowSampler sampler(graph, scene, "s", "m.xml", params);
    const data::Sample s = sampler.assemble(sampler.label(0, 101.9), std::nullopt);
    EXPECT_NE(agent(s, "ahead"), nullptr);
    EXPECT_EQ(agent(s, "far"), nullptr);  // 300 m away: never in the raster
  }
  params.neighbour_radius_m = 0;  // keep all
  const WindowSampler sampler(graph, scene, "s", "m.xml", params);
  const data::Sample s = sampler.assemble(sampler.label(0, 101.9), std::nullopt);
  EXPECT_NE(agent(s, "far"), nullptr);
  EXPECT_EQ(s.agents.size(), 3u);
}

TEST_F(WindowSamplerTest, GapsAndOffMapWindowsAreExcludedWithAReason) {
  data::Scene gap = test::corridor_scene(10, false);
  auto& samples = gap.tracks[0].samples;
  samples.erase(samples.begin() + 30, samples.begin() + 35);  // 0.6 s without a sample
  const WindowSampler with_gap(graph, gap, "s", "m.xml", params);
  EXPECT_EQ(with_gap.label(0, 101.9).excluded.value_or(""), "gap over 0.3 s in the target track");

  data::Scene off = test::corridor_scene(10, false);
  for (auto& s : off.tracks[0].samples) s.y_m += 40;
  const WindowSampler off_map(graph, off, "s", "m.xml", params);
  EXPECT_EQ(off_map.label(0, 101.9).excluded.value_or(""), "off the map");
}

// Issue 9: with track.label_on_map_part a window that runs past an Argoverse 2 log map's crop edge gets labels on its
// part on the map only; a sample needs all 30 future labels, so the window is excluded, with its own reason.
TEST_F(WindowSamplerTest, WindowCutAtTheMapsEdgeIsExcluded) {
  const std::filesystem::path fixtures = std::filesystem::path(TEST_DATA_DIR) / "labeler_map_cut";
  const map::LaneGraph cropped = map::read_argoverse2_json(fixtures / "log_map_archive_map-cut____TST_city_5.json");
  const data::Scene scene = data::read_argoverse_csv(fixtures / "leaves_the_map.csv");  // on the map to step 104
  params.labeler.track.label_on_map_part = true;
  const WindowSampler sampler(cropped, scene, "s", "m.json", params);
  EXPECT_FALSE(sampler.label(0, 1003.9).excluded);                                 // steps 20-69: on the map
  EXPECT_EQ(sampler.label(0, 1010.0).excluded.value_or(""), "off the map (cut)");  // steps 81-130
  params.labeler.track.label_on_map_part = false;
  const WindowSampler by_default(cropped, scene, "s", "m.json", params);
  EXPECT_EQ(by_default.label(0, 1010.0).excluded.value_or(""), "off the map");
}

TEST(MiningRule, KeepsEveryManeuverAndTheSeededFractionOfCruise) {
  MiningRule rule;
  rule.cruise_keep_fraction = 0.25;
  std::size_t kept = 0;
  const std::size_t n = 20000;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string vehicle = fmt::format("v{}", i);
    EXPECT_TRUE(rule.keeps(true, "run", vehicle, 10.0));
    if (rule.keeps(false, "run", vehicle, 10.0)) ++kept;
  }
  EXPECT_NEAR(static_cast<double>(kept) / n, 0.25, 0.015);
  // The decision is a function of the window: asking again, in any order, gives the same answer.
  for (std::size_t i = 0; i < 100; ++i)
    EXPECT_EQ(rule.keeps(false, "run", "v7", 12.3), rule.keeps(false, "run", "v7", 12.3));
  // Another seed keeps other windows.
  MiningRule other = rule;
  other.seed = 2;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < 1000; ++i)
    differ += rule.keeps(false, "run", std::to_string(i), 1.0) != other.keeps(false, "run", std::to_string(i), 1.0);
  EXPECT_GT(differ, 200u);
  rule.cruise_keep_fraction = 0;
  EXPECT_FALSE(rule.keeps(false, "run", "v1", 1.0));
  rule.enabled = false;
  EXPECT_TRUE(rule.keeps(false, "run", "v1", 1.0));
}

}  // namespace
}  // namespace actseq::pipeline
