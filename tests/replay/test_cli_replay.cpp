// actseq replay through the light actseq (handed over to actseq-replay): bad options are one error line and exit
// code 2, before SUMO starts; --help lists the command.
#include <gtest/gtest.h>

#include <string>

#include "cli_runner.hpp"

namespace actseq::test {
namespace {

const std::string kScenario = std::string(ACTSEQ_SCENARIO_DIR) + "/intersection4.json";
const std::string kModel = std::string(ACTSEQ_SOURCE_DIR) + "/results/models/cpu";

TEST(CliReplay, BadOptionsAreOneLineAndExitCodeTwo) {
  const ScratchDir dir;
  const std::string common =
      "replay --scenario '" + kScenario + "' --model '" + kModel + "' --out '" + (dir / "out").string() + "'";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {common + " --ego none --every 0", "--every"},
      {common + " --ego none --every 0.25", "whole number of 0.1 s steps"},
      {common + " --ego ''", "--ego"},
      {"replay --scenario '" + kScenario + "' --model '" + kModel + "' --ego none --out '" + kModel + "'",
       "must not replace an input"},
      // The predictor's options (issue #21's arms): --model only for the network, --knn-data only (and always) for knn.
      {"replay --scenario '" + kScenario + "' --ego none --out '" + (dir / "out").string() + "'", "--model"},
      {common + " --ego none --predictor cruise", "--model"},
      {"replay --scenario '" + kScenario + "' --ego none --predictor knn --out '" + (dir / "out").string() + "'",
       "--knn-data"},
      {common + " --ego none --hysteresis 0.3,0.6", "--hysteresis"},
  };
  for (const auto& [arguments, expected] : cases) {
    const CliResult r = run_actseq(arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments << "\n" << r.err;
    ASSERT_EQ(r.err_lines().size(), 1u) << arguments << "\n" << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << arguments;
  }
}

TEST(CliReplay, HelpListsReplay) {
  const CliResult r = run_actseq("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("replay"), std::string::npos);
}

}  // namespace
}  // namespace actseq::test
