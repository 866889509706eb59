// A SUMO dataset build split as a Slurm job array runs it (label `sumo`), without Slurm: every unit staged alone
// (`--unit N`, one array task each, in any order), then the merge (`--merge`), gives the bytes of the local build;
// the merge names what is missing (a failed task, a damaged shard, a round not submitted) and a rerun of that unit
// alone completes it. intersection4 for 60 s per run keeps each test within seconds.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/studies/dataset_build_sumo.hpp"
#include "cli_runner.hpp"
#include "dataset_build_fixtures.hpp"

namespace actseq::studies {
namespace {

namespace fs = std::filesystem;

const fs::path kScenario = fs::path(ACTSEQ_SCENARIO_DIR) / "intersection4.json";

// One round of three runs (1 train, 1 val, 1 test): units 0, 1, 2.
SumoBuildOptions one_round(const fs::path& out) {
  SumoBuildOptions o;
  o.scenarios = {kScenario};
  o.train_samples = 1;
  o.split = {1, 1, 1};
  o.duration_s = 60;
  o.out = out;
  o.quiet = true;
  return o;
}

SumoBuildOptions merge_of(SumoBuildOptions options) {
  options.simulate = false;
  return options;
}

// The dataset's files; build_report.json holds times and session counts, not the dataset.
std::vector<std::pair<std::string, std::string>> dataset_files(const fs::path& out) {
  auto files = test::folder_contents(out);
  std::erase_if(files, [](const auto& f) { return f.first == "build_report.json"; });
  return files;
}

std::string error_of(const SumoBuildOptions& options) {
  try {
    build_sumo_dataset(options);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// The commands scripts/slurm/dataset.sh submits: the local command line plus --unit N per task, then --merge.
TEST(SumoArrayBuild, UnitsStagedAloneThenMergedGiveTheLocalBuildsBytes) {
  const test::ScratchDir scratch("sumo-array-cli");
  const fs::path& dir = scratch.path();
  const auto command = [&](const fs::path& out, const std::string& extra) {
    return "dataset build --sumo --scenario '" + kScenario.string() +
           "' --duration 60 --split 1,1,1 --samples 1 --quiet --out '" + out.string() + "' " + extra;
  };
  const test::CliResult local = test::run_actseq(command(dir / "local", "--jobs 2"));
  ASSERT_EQ(local.exit_code, 0) << local.err;

  const test::CliResult plan = test::run_actseq(command(dir / "array", "--units-of-rounds 1"));
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_EQ(plan.out, "0-2\n");                     // what sbatch --array gets
  for (const std::string unit : {"2", "0", "1"}) {  // array tasks finish in any order
    const test::CliResult task = test::run_actseq(command(dir / "array", "--unit " + unit));
    ASSERT_EQ(task.exit_code, 0) << task.err;
  }
  EXPECT_FALSE(fs::exists(dir / "array" / "manifest.json"));  // tasks only stage: the merge finalizes
  const test::CliResult merge = test::run_actseq(command(dir / "array", "--merge"));
  ASSERT_EQ(merge.exit_code, 0) << merge.err;
  EXPECT_NE(merge.err.find("(0 simulated and labeled now, 3 staged alone taken in)"), std::string::npos) << merge.err;

  const data::DatasetReader local_dataset(dir / "local");
  const data::DatasetReader array_dataset(dir / "array");
  EXPECT_EQ(array_dataset.manifest().content_hash, local_dataset.manifest().content_hash);
  const auto local_files = dataset_files(dir / "local");
  ASSERT_GT(local_files.size(), 10U);
  EXPECT_TRUE(dataset_files(dir / "array") == local_files);  // every byte (EXPECT_EQ would print megabytes)
  EXPECT_FALSE(fs::exists(dir / "array" / ".work"));         // the units' folders go with the stage
}

TEST(SumoArrayBuild, TheMergeNamesTheUnitsToRunAndARerunOfOneUnitCompletesIt) {
  const test::ScratchDir scratch("sumo-array-rerun");
  const fs::path& dir = scratch.path();
  const SumoBuildOptions options = one_round(dir / "out");

  EXPECT_FALSE(stage_sumo_unit(options, data::BuildUnit{0}).already_staged);
  const SumoUnitReport test_unit = stage_sumo_unit(options, data::BuildUnit{2});
  EXPECT_EQ(test_unit.split, "test");
  EXPECT_EQ(test_unit.seed, 3U);
  // A damaged shard (a node died while the file system was flushing) fails its checksum: the unit is not staged.
  const fs::path shard = test_unit.folder / "test" / "shard-000002.bin";
  std::string bytes = read_file(shard);
  bytes[bytes.size() / 2] ^= 0x5a;
  write_file_atomically(shard, bytes);
  // Task 1 failed (or was cancelled): the merge simulates nothing and names the units to rerun.
  EXPECT_NE(error_of(merge_of(options)).find("round 0 lacks units 1-2 "), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "out" / "manifest.json"));

  EXPECT_FALSE(stage_sumo_unit(options, data::BuildUnit{2}).already_staged);  // the damaged unit, staged again
  EXPECT_NE(error_of(merge_of(options)).find("round 0 lacks units 1 "), std::string::npos);
  // The staged units do not depend on N: a build asking for more train samples than round 0 holds shares them, and
  // its merge asks for round 1's units.
  SumoBuildOptions more = options;
  more.train_samples = 1000000;
  EXPECT_GT(stage_sumo_unit(more, data::BuildUnit{1}).samples, 0U);
  EXPECT_TRUE(stage_sumo_unit(options, data::BuildUnit{1}).already_staged);
  EXPECT_NE(error_of(merge_of(more)).find("round 0 holds"), std::string::npos);
  EXPECT_NE(error_of(merge_of(more)).find("stage round 1 (units 3-5)"), std::string::npos);

  const SumoBuildReport merged = build_sumo_dataset(merge_of(options));
  EXPECT_EQ(merged.units, 3U);
  EXPECT_EQ(merged.runs_labeled, 0U);
  EXPECT_NO_THROW(data::DatasetReader(dir / "out").verify());
  EXPECT_THROW(stage_sumo_unit(options, data::BuildUnit{5001}), ConfigError);  // beyond --max-runs' 5001 units
}

}  // namespace
}  // namespace actseq::studies
