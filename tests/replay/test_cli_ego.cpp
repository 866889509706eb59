// actseq replay --ego-policy through the light actseq: the two-pass oracle end to end on a short arterial run with the
// pretrained model (results/models/cpu), and the option errors as one line with exit code 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "actseq/test/scratch_dir.hpp"
#include "cli_runner.hpp"

namespace actseq::test {
namespace {

namespace fs = std::filesystem;

std::string replay_arguments(const fs::path& out, const std::string& extra) {
  return std::string("replay --scenario '") + ACTSEQ_SCENARIO_DIR + "/arterial.json' --model '" + ACTSEQ_SOURCE_DIR +
         "/results/models/cpu' --ego f0.1 --seed 3 --duration 45 --every 1 --no-video --quiet --threads 1 --out '" +
         out.string() + "' " + extra;
}

TEST(CliEgo, DefaultThenOracleReplayWriteTheEgosRunAndItsLaneChanges) {
  const ScratchDir dir("cli_ego");
  const CliResult by_default = run_actseq(replay_arguments(dir / "default", "--ego-policy default"));
  ASSERT_EQ(by_default.exit_code, 0) << by_default.err;
  for (const char* file : {"ego.json", "ego_series.csv", "lane_changes.csv"})
    EXPECT_TRUE(fs::exists(dir / "default" / file)) << file;
  const nlohmann::json ego = nlohmann::json::parse(slurp(dir / "default" / "ego.json"));
  EXPECT_EQ(ego["ego_id"], "f0.1");
  EXPECT_EQ(ego["policy"], "default");
  EXPECT_EQ(ego["metrics"]["interventions"], 0);  // the default ego is only watched
  EXPECT_GT(ego["metrics"]["samples"].get<int>(), 100);

  const std::string reference = "--oracle-reference '" + (dir / "default" / "lane_changes.csv").string() + "'";
  const CliResult oracle = run_actseq(replay_arguments(dir / "oracle", "--ego-policy oracle " + reference));
  ASSERT_EQ(oracle.exit_code, 0) << oracle.err;
  const nlohmann::json oracle_ego = nlohmann::json::parse(slurp(dir / "oracle" / "ego.json"));
  EXPECT_EQ(oracle_ego["policy"], "oracle");
  EXPECT_EQ(oracle_ego["metrics"]["samples"], ego["metrics"]["samples"]);  // the same ego over the same time

  // The reference inside the folder the replay would replace: refused before any work, and the reference stays.
  const CliResult inside = run_actseq(replay_arguments(dir / "default", "--ego-policy oracle " + reference));
  EXPECT_EQ(inside.exit_code, 2) << inside.err;
  ASSERT_EQ(inside.err_lines().size(), 1U) << inside.err;
  EXPECT_NE(inside.err.find("--oracle-reference"), std::string::npos) << inside.err;
  EXPECT_TRUE(fs::exists(dir / "default" / "lane_changes.csv"));
  EXPECT_TRUE(fs::exists(dir / "default" / "ego.json"));
}

TEST(CliEgo, BadEgoOptionsAreOneLineAndExitCodeTwo) {
  const ScratchDir dir("cli_ego_bad");
  const fs::path out = dir / "out";
  for (const auto& [extra, expected] : std::vector<std::pair<std::string, std::string>>{
           {"--ego-policy oracle", "--oracle-reference"},
           {"--ego-policy prediction --oracle-reference x.csv", "--oracle-reference"},
           {"--oracle-reference x.csv", "--oracle-reference"},
           {"--ego-policy fast", "--ego-policy"},
           {"--ego-policy default --cut-in-threshold 1.5", "--cut-in-threshold"},
           // Options of a controlled ego without --ego-policy were ignored (#24 class 6).
           {"--look-behind 15", "need --ego-policy"},
           {"--oracle-miss 0.5", "only for --ego-policy oracle"},
           {"--knn-k 3", "--knn-k is only for --predictor knn"},
           {"--gap-decision yield", "need --ego-policy"},
           {"--oracle-seed 5", "--oracle-seed is only for --ego-policy oracle"},
           {"--ego-policy prediction --oracle-seed 5", "--oracle-seed is only for --ego-policy oracle"},
       }) {
    SCOPED_TRACE(extra);
    const CliResult r = run_actseq(replay_arguments(out, extra));
    EXPECT_EQ(r.exit_code, 2);
    ASSERT_EQ(r.err_lines().size(), 1U) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  // --ego none predicts every vehicle: a radius would be ignored.
  const CliResult radius = run_actseq(
      std::string("replay --scenario '") + ACTSEQ_SCENARIO_DIR + "/arterial.json' --model '" + ACTSEQ_SOURCE_DIR +
      "/results/models/cpu' --ego none --radius 30 --duration 5 --no-video --out '" + out.string() + "'");
  EXPECT_EQ(radius.exit_code, 2);
  ASSERT_EQ(radius.err_lines().size(), 1U) << radius.err;
  EXPECT_NE(radius.err.find("--radius has no effect with --ego none"), std::string::npos) << radius.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace actseq::test
