// `actseq dataset stats` and `actseq dataset check`, run as a user runs them.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "actseq/data/dataset_stats.hpp"
#include "test_dataset_samples.hpp"

namespace actseq {
namespace {

using test::build_small_dataset;
using test::small_units;
using test::TempDir;

const std::string kGolden = std::string(TEST_DATA_DIR) + "/dataset/golden_small.json";

struct CliResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

CliResult actseq(const std::string& arguments) {
  const std::string command = std::string(ACTSEQ_BINARY) + " " + arguments + " 2>&1";
  CliResult run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return run;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) run.output.append(buffer, n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

TEST(CliDatasetStats, PrintsTableOneAndWritesTheFiles) {
  TempDir dir{"cli_stats"};
  build_small_dataset(dir / "ds");
  const CliResult run = actseq("dataset stats " + (dir / "ds").string() + " --out " + (dir / "tables").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("| train | 7 | 74.8% | 16.7% | 0.0% | 4.8% | 3.8% |"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("| val | 3 | 2 | 66.7% |"), std::string::npos) << run.output;
  EXPECT_EQ(read_file(dir / "tables/label_distribution.csv"),
            "split,samples,future_steps,c_percent,tl_percent,tr_percent,ll_percent,lr_percent\n"
            "train,7,210,74.762,16.667,0.000,4.762,3.810\n"
            "val,2,60,50.000,0.000,50.000,0.000,0.000\n");
  EXPECT_TRUE(std::filesystem::exists(dir / "tables/windows.csv"));
}

TEST(CliDatasetStats, DefaultOutputFolderIsInsideTheDataset) {
  TempDir dir{"cli_stats_default"};
  build_small_dataset(dir / "ds");
  ASSERT_EQ(actseq("dataset stats " + (dir / "ds").string()).exit_code, 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "ds/stats/label_distribution.md"));
}

TEST(CliDatasetStats, FolderWithoutManifestIsAnInputError) {
  TempDir dir{"cli_stats_missing"};
  const CliResult run = actseq("dataset stats " + dir.path().string());
  EXPECT_EQ(run.exit_code, 3);
  EXPECT_NE(run.output.find("manifest.json: missing: not an actseq dataset folder"), std::string::npos) << run.output;
}

TEST(CliDatasetCheck, PassesOnTheGoldenFixture) {
  TempDir dir{"cli_check_pass"};
  build_small_dataset(dir / "ds");
  const CliResult run = actseq("dataset check " + (dir / "ds").string() + " --golden " + kGolden);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("matches"), std::string::npos) << run.output;
}

TEST(CliDatasetCheck, OneChangedLabelFailsWithAnExplanation) {
  TempDir dir{"cli_check_fail"};
  auto units = small_units();
  units[1].samples[1].future_labels[0] = data::Action::turn_right;  // val: one cruise step becomes tr
  build_small_dataset(dir / "ds", units);
  const CliResult run = actseq("dataset check " + (dir / "ds").string() + " --golden " + kGolden);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("val: share of c 50.00% expected, 48.33% actual (30 of 60 future steps expected, 29 of "
                            "60 actual)"),
            std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("val: share of tr 50.00% expected, 51.67% actual"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("content hash"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("actseq: error: " + (dir / "ds").string() + " differs from " + kGolden +
                            ": 4 differences (listed above)"),
            std::string::npos)
      << run.output;
}

TEST(CliDatasetCheck, WriteCreatesAGoldenFileThatThenPasses) {
  TempDir dir{"cli_check_write"};
  auto units = small_units();
  units[0].samples.pop_back();
  build_small_dataset(dir / "ds", units);
  const std::string golden = (dir / "golden.json").string();
  ASSERT_EQ(actseq("dataset check " + (dir / "ds").string() + " --golden " + golden + " --write").exit_code, 0);
  EXPECT_EQ(data::read_golden(golden).find("train")->samples, 6u);
  EXPECT_EQ(actseq("dataset check " + (dir / "ds").string() + " --golden " + golden).exit_code, 0);
  EXPECT_EQ(actseq("dataset check " + (dir / "ds").string() + " --golden " + kGolden).exit_code, 1);
}

TEST(CliDatasetCheck, CorruptedShardFailsBeforeComparing) {
  TempDir dir{"cli_check_corrupt"};
  build_small_dataset(dir / "ds");
  {
    std::fstream file(dir / "ds/val/shard-000001.bin", std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(100);
    file.put('\x11');
  }
  const CliResult run = actseq("dataset check " + (dir / "ds").string() + " --golden " + kGolden);
  EXPECT_EQ(run.exit_code, 3);
  EXPECT_NE(run.output.find("shard-000001.bin: bad checksum"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace actseq
