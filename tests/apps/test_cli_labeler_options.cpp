// The labeler's --config and --set, declared once for the three commands that label: the same help, the same
// errors, checked before any work (no simulation starts, no folder is written).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace actseq::test {

namespace {

// Each command that labels, with the options it needs besides --config/--set, writing into `out`.
std::vector<std::string> labeling_commands(const std::filesystem::path& out) {
  const std::string scenario = std::string(ACTSEQ_SCENARIO_DIR) + "/intersection4.json";
  return {
      "label --map '" + fixture("pruned_argoverse_PIT_90001_vector_map.xml") + "' --tracks '" +
          fixture("scene_PIT.csv") + "' --out '" + (out / "labels.csv").string() + "'",
      "sim check-labeler --scenario '" + scenario + "' --duration 10 --out '" + out.string() + "'",
      "dataset build --sumo --scenario '" + scenario + "' --samples 10 --duration 10 --out '" + out.string() + "'",
  };
}

std::string option_help(const std::string& help, const std::string& option) {
  const std::size_t at = help.find(option + " ");
  if (at == std::string::npos) return {};
  return help.substr(at, help.find("\n  -", at + 1) - at);
}

}  // namespace

TEST(CliLabelerOptions, SameHelpOnEveryCommandThatLabels) {
  const CliResult label = run_actseq("label --help");
  ASSERT_EQ(label.exit_code, 0) << label.err;
  const std::string config_help = option_help(label.out, "--config");
  const std::string set_help = option_help(label.out, "--set");
  ASSERT_NE(config_help.find("JSON"), std::string::npos) << label.out;
  ASSERT_NE(set_help.find("lanes.use_heading=false"), std::string::npos) << label.out;
  for (const char* command : {"sim check-labeler --help", "dataset build --help"}) {
    const CliResult r = run_actseq(command);
    ASSERT_EQ(r.exit_code, 0) << command << ": " << r.err;
    EXPECT_EQ(option_help(r.out, "--config"), config_help) << command;
    EXPECT_EQ(option_help(r.out, "--set"), set_help) << command;
  }
}

TEST(CliLabelerOptions, BadOverrideOrConfigFailsBeforeAnyWork) {
  const ScratchDir dir("labeler_options");
  std::ofstream(dir / "broken.json") << R"({"lanes": {"use_heading": )";
  for (const std::string& command : labeling_commands(dir / "out")) {
    CliResult r = run_actseq(command + " --set lanes.neighbour_weight=3");
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.err;
    EXPECT_EQ(r.err_lines().size(), 1u) << command << ": " << r.err;
    EXPECT_NE(r.err.find("lanes.neighbour_weight"), std::string::npos) << command << ": " << r.err;

    r = run_actseq(command + " --set lanes.no_such_key=1");
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find("no_such_key"), std::string::npos) << command << ": " << r.err;

    r = run_actseq(command + " --config '" + (dir / "broken.json").string() + "'");
    EXPECT_NE(r.exit_code, 0) << command;
    EXPECT_NE(r.err.find("broken.json"), std::string::npos) << command << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << command;
  }
}

}  // namespace actseq::test
