// actseq replay --predictor cruise in SUMO (labelled sumo): the whole command without a network on the closed-loop
// merge, its ego under the prediction policy: always cruise never opens a gap, and the files carry the predictor and
// the open-loop companions.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/replay/replay.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::replay {
namespace {

namespace fs = std::filesystem;

TEST(ReplayArmsSumo, AlwaysCruiseNeverOpensAGapAndWritesTheOpenLoopCompanions) {
  const test::ScratchDir dir("replay_arms_sumo");
  ReplayOptions o;
  o.scenario = fs::path(ACTSEQ_SCENARIO_DIR) / "closed_loop_merge.json";
  o.predictor.kind = PredictorKind::cruise;
  o.ego = EgoSelection::parse("f0.3");
  o.seed = 101;
  o.duration_s = 60;
  o.video = false;
  o.threads = 1;
  o.out = dir / "out";
  o.hysteresis = {0.7, 0.3};  // not the default: the report's command names it
  EgoRunOptions ego;
  ego.policy = EgoPolicy::prediction;
  o.ego_control = ego;
  const ReplaySummary s = run_replay(o);
  ASSERT_TRUE(s.ego_run);
  EXPECT_GT(s.predictions, 0U);
  EXPECT_GT(s.ego_run->metrics.samples, 100U);
  EXPECT_TRUE(s.ego_run->interventions.empty());  // nothing is ever predicted to cut in
  const nlohmann::json ego_json = nlohmann::json::parse(read_file(o.out / "ego.json"));
  EXPECT_EQ(ego_json["metrics"]["interventions"], 0);
  const nlohmann::json m = nlohmann::json::parse(read_file(o.out / "metrics.json"));
  EXPECT_EQ(m["predictor"], "cruise");
  EXPECT_EQ(m["model_name"], "cruise");
  EXPECT_EQ(m["model"], "");
  // Cruise never alarms: no false alarm, every observed event missed, no flicker.
  const nlohmann::json& ll = m["open_loop"]["classes"]["ll"]["sweep"][0];
  EXPECT_EQ(ll["alarms"], 0);
  EXPECT_EQ(ll["false_alarms"], 0);
  EXPECT_EQ(ll["detected"], 0);
  EXPECT_EQ(m["open_loop"]["flicker"]["most_likely_changes"], 0);
  EXPECT_GT(m["open_loop"]["scored_predictions"].get<std::size_t>(), 0U);
  const std::string report = read_file(o.out / "report.md");
  EXPECT_NE(report.find("--predictor cruise"), std::string::npos);
  EXPECT_NE(report.find("--hysteresis 0.7,0.3"), std::string::npos);
  EXPECT_EQ(m["open_loop"]["hysteresis"]["on"], 0.7);
  EXPECT_NE(report.find("## Open loop"), std::string::npos);
  EXPECT_GT(fs::file_size(o.out / "open_loop.png"), 1000U);
}

}  // namespace
}  // namespace actseq::replay
