#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/sim/run_folder.hpp"
#include "actseq/studies/labeler_check.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::studies {

namespace fs = std::filesystem;
using data::Action;

TEST(NoiseLevels, ScaleBiasAndCleanLevelZero) {
  const sim::NoiseParams reference;  // 0.3 m, bias 0.2 m, 2 % drops
  const auto clean = noise_at_level(reference, 0.0);
  EXPECT_EQ(clean.position_sigma_m, 0.0);
  EXPECT_EQ(clean.bias_sigma_m, 0.0);
  EXPECT_EQ(clean.drop_probability, 0.0);
  const auto double_noise = noise_at_level(reference, 0.6);
  EXPECT_DOUBLE_EQ(double_noise.bias_sigma_m, 2 * reference.bias_sigma_m);
  EXPECT_EQ(double_noise.drop_probability, reference.drop_probability);
}

// A thread count over the limit is refused by the options' own check (the CLI runs it before any simulation).
TEST(LabelerCheckOptionsValidate, RefusesAThreadCountOverTheLimit) {
  LabelerCheckOptions options;
  EXPECT_NO_THROW(options.validate());
  options.threads = max_thread_count + 1;
  try {
    options.validate();
    FAIL() << "threads over the limit accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("labeling threads"), std::string::npos) << e.what();
  }
}

TEST(ReadTruthRun, BrokenFolderNamesTheFile) {
  const test::ScratchDir scratch("truth_run_broken");
  const fs::path& dir = scratch.path();
  write_file_atomically(dir / "manifest.json", "{\"scenario\": \"x\"");
  try {
    (void)sim::read_truth_run(dir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
  }
}

namespace {
int run(const std::string& command, std::string* output = nullptr) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buffer[4096];
  std::string text;
  while (fgets(buffer, sizeof buffer, pipe)) text += buffer;
  if (output) *output = text;
  return WEXITSTATUS(pclose(pipe));
}

std::string check_command(const fs::path& out) {
  return std::string(ACTSEQ_BINARY) + " sim check-labeler --scenario " + ACTSEQ_SOURCE_DIR +
         "/scenarios/intersection4.json --duration 60 --seeds 1 --noise 0,0.3 --failure-pictures 2 --out " +
         out.string();
}
}  // namespace

// End to end: a 60 s run of the 4-way intersection, labeled and compared with the truth.
TEST(CheckLabelerCli, ShortScenarioEndToEnd) {
  const test::ScratchDir scratch("check_labeler_e2e");
  const fs::path out = scratch / "out";
  std::string log;
  ASSERT_EQ(run(check_command(out), &log), 0) << log;
  const auto report = nlohmann::json::parse(read_file(out / "report.json"));
  ASSERT_EQ(report["levels"].size(), 2u);
  const auto& clean = report["levels"][0]["windows"];
  EXPECT_GT(clean["counts"]["truth_labelable"].get<int>(), 50);
  EXPECT_GT(clean["per_step_accuracy"].get<double>(), 0.9);  // the labeler on clean SUMO tracks
  for (const char* key : {"c", "tl", "tr", "ll", "lr"}) EXPECT_TRUE(clean["f1"].contains(key)) << key;
  EXPECT_TRUE(clean["boundary_error_s"]["start"].contains("median"));
  // The error anatomy splits exactly the lane-change rows of the confusion matrix (truth ll/lr, labelled otherwise).
  const auto& anatomy = clean["error_anatomy"];
  std::istringstream confusion(read_file(out / "confusion_noise_0.0.csv"));
  std::string line;
  std::uint64_t lane_change_steps = 0, lane_change_missed = 0;
  for (int row = -1; std::getline(confusion, line); ++row) {
    if (row != 3 && row != 4) continue;  // header, then c, tl, tr, ll, lr
    std::istringstream cells(line);
    std::string cell;
    std::getline(cells, cell, ',');  // the row's name
    for (int col = 0; std::getline(cells, cell, ','); ++col) {
      lane_change_steps += std::stoull(cell);
      if (col != row) lane_change_missed += std::stoull(cell);
    }
  }
  EXPECT_GT(lane_change_steps, 0u);
  EXPECT_EQ(anatomy["lane_change_steps"].get<std::uint64_t>(), lane_change_steps);
  EXPECT_EQ(anatomy["missed_in_changes_cut_at_start"].get<std::uint64_t>() +
                anatomy["missed_in_changes_cut_at_end"].get<std::uint64_t>() +
                anatomy["missed_in_complete_changes"].get<std::uint64_t>(),
            lane_change_missed);
  EXPECT_LE(anatomy["ordered_failures_with_cut_maneuver"].get<std::uint64_t>(),
            anatomy["ordered_failures"].get<std::uint64_t>());
  EXPECT_EQ(anatomy["ordered_failures"].get<std::uint64_t>(),
            clean["counts"]["truth_labelable"].get<std::uint64_t>() - clean["counts"]["rejected"].get<std::uint64_t>() -
                clean["counts"]["ordered_exact"].get<std::uint64_t>());
  EXPECT_TRUE(fs::exists(out / "report.md"));
  EXPECT_TRUE(fs::exists(out / "confusion_noise_0.3.png"));
  // A rerun reuses the simulation and reproduces the report exactly.
  const std::string first = read_file(out / "report.json");
  ASSERT_EQ(run(check_command(out)), 0);
  EXPECT_EQ(read_file(out / "report.json"), first);
}

TEST(CheckLabelerCli, MissingScenarioIsAClearError) {
  const test::ScratchDir scratch("check_labeler_missing");
  std::string log;
  EXPECT_NE(run(std::string(ACTSEQ_BINARY) + " sim check-labeler --scenario /nonexistent.json --out " +
                    (scratch / "out").string(),
                &log),
            0);
  EXPECT_NE(log.find("nonexistent.json"), std::string::npos) << log;
}

}  // namespace actseq::studies
