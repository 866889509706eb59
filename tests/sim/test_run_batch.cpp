// Run batches against real SUMO (label `sumo`): each seed simulated in its own child process, the folders what
// `actseq sim run --noise 0 --bias 0 --drop 0` writes, complete folders reused, failures named by seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/folder_lock.hpp"
#include "actseq/sim/run_batch.hpp"
#include "actseq/sim/run_folder.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::sim {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

const fs::path kScenario = fs::path(ACTSEQ_SCENARIO_DIR) / "intersection4.json";

RunBatchOptions two_seeds() {
  RunBatchOptions o;
  o.scenario = kScenario;
  o.seeds = {5, 3};
  o.duration_s = 10;
  o.jobs = 2;
  o.quiet = true;
  return o;
}

TEST(RunBatch, EachSeedInItsOwnProcessWritesTheFolderSimRunWrites) {
  const ScratchDir dir("batch");
  const std::vector<fs::path> dirs = run_batch(two_seeds(), dir / "runs");
  ASSERT_EQ(dirs, (std::vector<fs::path>{dir / "runs" / "seed-5", dir / "runs" / "seed-3"}));  // in seed order
  for (const fs::path& d : dirs) {
    const TruthRun run = read_truth_run(d);
    EXPECT_EQ(run.scenario_name, "intersection4");
    EXPECT_FALSE(run.vehicles.empty());
  }
  EXPECT_EQ(read_truth_run(dirs[0]).seed, 5u);
  EXPECT_FALSE(fs::exists(dir / "runs" / FolderLock::file_name));  // unlocked when done

  // The same run through the command line (with --noise 0 --bias 0 --drop 0, as the batch promises).
  const std::string command = std::string(ACTSEQ_BINARY) + " sim run --quiet --duration 10 --seed 5 --noise 0 " +
                              "--bias 0 --drop 0 --scenario " + kScenario.string() + " --out " + (dir / "cli").string();
  ASSERT_EQ(std::system(command.c_str()), 0);
  for (const char* file : {"truth.csv", "vehicles.csv", "tracks.csv"})
    EXPECT_EQ(read_file(dirs[0] / file), read_file(dir / "cli" / file)) << file;
}

TEST(RunBatch, AFolderWithAManifestIsReusedAndALockedWorkFolderRefused) {
  const ScratchDir dir("batch_resume");
  RunBatchOptions options = two_seeds();
  options.seeds = {4};
  run_batch(options, dir / "runs");
  write_file_atomically(dir / "runs" / "seed-4" / "truth.csv", "reused");  // a rerun would overwrite this
  run_batch(options, dir / "runs");
  EXPECT_EQ(read_file(dir / "runs" / "seed-4" / "truth.csv"), "reused");

  const FolderLock other_batch(dir / "runs");
  try {
    run_batch(options, dir / "runs");
    FAIL() << "two batches in one folder";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is being simulated into by pid"), std::string::npos) << e.what();
  }
}

// A network netconvert refuses: the child fails; the parent names the seed and quotes the child's error line.
TEST(RunBatch, AFailedRunNamesTheFirstFailingSeedAndTheChildsError) {
  const ScratchDir dir("batch_fail");
  fs::create_directories(dir / "networks");
  for (const char* f : {"intersection4.edg.xml", "intersection4.con.xml"})
    fs::copy_file(kScenario.parent_path() / "networks" / f, dir / "networks" / f);
  write_file_atomically(dir / "networks" / "intersection4.nod.xml", "<nodes><node id=\"a\" x=\"0\"/></nodes>\n");
  fs::copy_file(kScenario, dir / "broken.json");
  RunBatchOptions options = two_seeds();
  options.scenario = dir / "broken.json";
  options.seeds = {7, 2, 9};
  try {
    run_batch(options, dir / "runs");
    FAIL() << "a batch over a broken network succeeded";
  } catch (const ExternalError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("simulation of seed 7 failed: ", 0), 0u) << message;  // the first in the list
    EXPECT_NE(message.find("netconvert failed"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(dir / "runs" / "seed-7" / "manifest.json"));
}

TEST(RunBatch, OptionsAreChecked) {
  RunBatchOptions options = two_seeds();
  options.jobs = 0;
  EXPECT_THROW(options.validate(), ConfigError);
  options.jobs = 100000;
  EXPECT_THROW(options.validate(), ConfigError);
  options = two_seeds();
  options.seeds.clear();
  EXPECT_THROW(options.validate(), ConfigError);
  options = two_seeds();
  options.scenario = "/nonexistent.json";
  EXPECT_THROW(options.validate(), ConfigError);
}

}  // namespace
}  // namespace actseq::sim
