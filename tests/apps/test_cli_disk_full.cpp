// Issue #24 class 6 through the built binaries: a full disk and a read-only file system keep their reason ("No space
// left on device", "Read-only file system") in the one error line of every command that writes outside training
// (label, dataset build, sim run, predict, eval, replay), exit 6, and name the user's path, not a temporary's. The
// file systems are small tmpfs mounts: the tests need root and mount(8) and are skipped without them.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_runner.hpp"

namespace actseq::test {
namespace {

namespace fs = std::filesystem;

std::string q(const fs::path& path) {
  std::string quoted = "'";
  quoted += path.string();
  quoted += "'";
  return quoted;
}

class CliDiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(full_);
    fs::create_directories(read_only_);
    // 256 KiB: the inputs live outside it, so only the outputs meet the full disk.
    if (std::system(("mount -t tmpfs -o size=256k actseq-test-full " + q(full_) + " 2>/dev/null").c_str()) != 0)
      GTEST_SKIP() << "mounting a small tmpfs needs root and mount(8)";
    mounted_full_ = true;
    if (std::system(("mount -t tmpfs -o ro,size=64k actseq-test-ro " + q(read_only_) + " 2>/dev/null").c_str()) != 0)
      GTEST_SKIP() << "mounting a read-only tmpfs failed";
    mounted_read_only_ = true;
    {  // fill it: a write stops at ENOSPC
      std::ofstream filler(full_ / "filler", std::ios::binary);
      const std::string block(4096, 'x');
      for (int i = 0; i < 1000 && filler; ++i) filler << block;
    }
    fs::copy_file(fixture("pruned_argoverse_PIT_90001_vector_map.xml"), map_);
    fs::copy_file(fixture("scene_PIT.csv"), tracks_);
    fs::create_directories(dir_ / "av/train/data");
    fs::create_directories(dir_ / "maps");
    fs::copy_file(tracks_, dir_ / "av/train/data/1.csv");
    fs::copy_file(map_, dir_ / "maps" / map_.filename());
  }
  void TearDown() override {
    if (mounted_full_) {
      EXPECT_EQ(std::system(("umount " + q(full_)).c_str()), 0);
    }
    if (mounted_read_only_) {
      EXPECT_EQ(std::system(("umount " + q(read_only_)).c_str()), 0);
    }
  }
  // Exit 6 and one error line, the last on stderr (progress lines may come before it), that names `path` and says
  // `reason`.
  static void expect_reason(const CliResult& r, const fs::path& path, const std::string& reason) {
    EXPECT_EQ(r.exit_code, 6) << r.err;
    ASSERT_FALSE(r.err_lines().empty());
    EXPECT_EQ(r.err_lines().back().rfind("actseq: error: ", 0), 0U) << r.err;
    EXPECT_EQ(r.err.find("actseq: error: "), r.err.rfind("actseq: error: ")) << r.err;
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(path.string()), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("unknown reason"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("invalid XML"), std::string::npos) << r.err;
  }
  std::string dataset_build(const fs::path& out) const {
    return "dataset build --argoverse " + q(dir_ / "av") + " --maps " + q(dir_ / "maps") + " --out " + q(out) +
           " --quiet";
  }

  ScratchDir dir_{"cli_disk_full"};
  fs::path full_ = dir_ / "full";
  fs::path read_only_ = dir_ / "ro";
  fs::path map_ = dir_ / "pruned_argoverse_PIT_90001_vector_map.xml";
  fs::path tracks_ = dir_ / "scene.csv";
  bool mounted_full_ = false;
  bool mounted_read_only_ = false;
};

constexpr const char* kFull = "No space left on device";
constexpr const char* kReadOnly = "Read-only file system";

// Before: "cannot write FULL/l.csv.tmp.<pid>...." without a reason (the staged file's name), and dataset build's
// "write failed for FULL/ds/build.json: unknown reason".
TEST_F(CliDiskFull, LabelAndDatasetBuildSayDiskFullOrReadOnly) {
  const std::string label = "label --map " + q(map_) + " --tracks " + q(tracks_) + " --agents all";
  expect_reason(run_actseq(label + " --out " + q(full_ / "l.csv")), full_ / "l.csv", kFull);
  expect_reason(run_actseq(label + " --out " + q(dir_ / "l.csv") + " --summary " + q(full_ / "s.jsonl")),
                full_ / "s.jsonl", kFull);
  expect_reason(run_actseq(label + " --out " + q(read_only_ / "l.csv")), read_only_ / "l.csv", kReadOnly);
  expect_reason(run_actseq(dataset_build(full_ / "ds")), full_ / "ds", kFull);
  expect_reason(run_actseq(dataset_build(read_only_ / "ds")), read_only_ / "ds", kReadOnly);
}

#ifdef ACTSEQ_TEST_HAVE_SUMO
// Before: netconvert exits 0 with its network cut short on a full disk, and sim run said "network.net.xml:1: invalid
// XML: No document element found" (exit 3).
TEST_F(CliDiskFull, SimRunSaysDiskFullNotMalformedXml) {
  const fs::path scenario = dir_ / "intersection4.json";
  fs::copy_file(fs::path(ACTSEQ_SCENARIO_DIR) / "intersection4.json", scenario);
  fs::copy(fs::path(ACTSEQ_SCENARIO_DIR) / "networks", dir_ / "networks", fs::copy_options::recursive);
  const std::string run = "sim run --scenario " + q(scenario) + " --seed 1 --duration 10 --out ";
  expect_reason(run_actseq(run + q(full_ / "run")), full_ / "run", kFull);
  expect_reason(run_actseq(run + q(read_only_ / "run")), read_only_ / "run", kReadOnly);
}
#endif

#ifdef ACTSEQ_TEST_HAVE_TORCH
TEST_F(CliDiskFull, PredictEvalAndReplaySayDiskFullOrReadOnly) {
  const fs::path dataset = dir_ / "ds";
  ASSERT_EQ(run_actseq(dataset_build(dataset)).exit_code, 0);
  const std::string model = q(fs::path(ACTSEQ_SOURCE_DIR) / "results/models/cpu");
  const std::string predict =
      "predict --model " + model + " --data " + q(dataset) + " --split train --threads 1 --out ";
  expect_reason(run_actseq(predict + q(full_ / "p.bin")), full_ / "p.bin", kFull);
  expect_reason(run_actseq(predict + q(read_only_ / "p.bin")), read_only_ / "p.bin", kReadOnly);
  const std::string eval = "eval --model " + model + " --data " + q(dataset) + " --split train --threads 1 --out ";
  expect_reason(run_actseq(eval + q(full_ / "ev")), full_ / "ev", kFull);
  expect_reason(run_actseq(eval + q(read_only_ / "ev")), read_only_ / "ev", kReadOnly);
#ifdef ACTSEQ_TEST_HAVE_SUMO
  const fs::path scenario = fs::path(ACTSEQ_SCENARIO_DIR) / "closed_loop_merge.json";  // only read
  const std::string replay = "replay --quiet --no-video --scenario " + q(scenario) + " --model " + model +
                             " --ego auto --duration 2 --threads 1 --out ";
  expect_reason(run_actseq(replay + q(full_ / "rp")), full_ / "rp", kFull);
  expect_reason(run_actseq(replay + q(read_only_ / "rp")), read_only_ / "rp", kReadOnly);
#endif
}
#endif

}  // namespace
}  // namespace actseq::test
