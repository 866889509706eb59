// Issue #13 through the built binary: outputs never destroy inputs, a failed command leaves no state, numbers have
// limits, and every error is one "actseq: error:" line with an exit code from the table of `actseq --help`.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "cli_runner.hpp"
#include "test_dataset_samples.hpp"

namespace actseq::test {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string q(const fs::path& path) { return "'" + path.string() + "'"; }

// The one error format: exactly one stderr line starting "actseq: error: ", no terminal control byte in it.
void expect_one_error_line(const CliResult& r, int exit_code) {
  EXPECT_EQ(r.exit_code, exit_code) << r.err;
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("actseq: error: ", 0), 0u) << r.err;
  const std::string line = r.err_lines()[0];
  for (const char c : line) EXPECT_TRUE(c == '\t' || static_cast<unsigned char>(c) >= 0x20) << r.err;
}

pid_t dead_pid() {  // a reaped child: its pid names no process
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

// Inputs are copies in a scratch folder: a command that wrongly wrote over them cannot touch tests/fixtures.
class CliHardening : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::copy_file(fixture("pruned_argoverse_PIT_90001_vector_map.xml"), map);
    fs::copy_file(fixture("scene_PIT.csv"), tracks);
    map_bytes = slurp(map);
    tracks_bytes = slurp(tracks);
  }
  void expect_inputs_unchanged() const {
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(map)));
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(tracks)));
    EXPECT_EQ(slurp(map), map_bytes);
    EXPECT_EQ(slurp(tracks), tracks_bytes);
  }
  std::string label_inputs() const { return "label --map " + q(map) + " --tracks " + q(tracks); }

  ScratchDir dir;
  fs::path map = dir / "pruned_argoverse_PIT_90001_vector_map.xml";
  fs::path tracks = dir / "scene.csv";
  std::string map_bytes, tracks_bytes;
};

// --- 1. outputs never destroy inputs -------------------------------------------------------------------------

TEST_F(CliHardening, LabelOutputsThatNameAnInputAreRefused) {
  fs::create_symlink(tracks, dir / "link.csv");
  for (const std::string& outputs :
       {"--out " + q(tracks), "--out " + q(map), "--out " + q(dir / "sub" / ".." / "scene.csv"),
        "--out " + q(dir / "link.csv"), "--out " + q(dir / "l.csv") + " --summary " + q(tracks),
        "--out " + q(dir / "l.csv") + " --summary " + q(dir / "l.csv"),
        "--out " + q(dir / "l.csv") + " --plot " + q(tracks)}) {
    const CliResult r = run_actseq(label_inputs() + " " + outputs);
    expect_one_error_line(r, 2);
    EXPECT_NE(r.err.find("--"), std::string::npos) << r.err;
    expect_inputs_unchanged();
  }
  EXPECT_FALSE(fs::exists(dir / "l.csv"));
  const CliResult both = run_actseq(label_inputs() + " --out " + q(tracks));
  EXPECT_NE(both.err.find("--out"), std::string::npos) << both.err;
  EXPECT_NE(both.err.find("--tracks"), std::string::npos) << both.err;
}

TEST_F(CliHardening, LabelIntoAFifoWritesThroughIt) {
  const fs::path fifo = dir / "labels.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // A reader in the background, as `actseq label --out >(gzip > x)` would have.
  run_actseq(label_inputs() + " --out " + q(fifo) + " >/dev/null & cat " + q(fifo) + " > " + q(dir / "received.csv") +
             "; wait; true");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(slurp(dir / "received.csv").rfind("TRACK_ID,TIMESTAMP,X,Y,VX,VY,LANE_ID,ACTION,CONFIDENCE\n", 0), 0u);
}

TEST_F(CliHardening, LabelThroughASymlinkKeepsTheLink) {
  write_text(dir / "real.csv", "old\n");
  fs::create_symlink(dir / "real.csv", dir / "labels.csv");
  const CliResult r = run_actseq(label_inputs() + " --out " + q(dir / "labels.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "labels.csv"));
  EXPECT_EQ(slurp(dir / "real.csv").rfind("TRACK_ID,", 0), 0u);
}

TEST_F(CliHardening, MapRenderOverItsMapIsRefused) {
  const CliResult r = run_actseq("map render " + q(map) + " --out " + q(map));
  expect_one_error_line(r, 2);
  expect_inputs_unchanged();
}

TEST(CliHardeningDataset, CheckWriteIntoTheDatasetIsRefused) {
  TempDir dir{"cli_harden_golden"};
  build_small_dataset(dir / "ds");
  const std::string manifest = slurp(dir / "ds" / "manifest.json");
  for (const char* golden : {"manifest.json", "golden.json", "sub/golden.json"}) {
    const CliResult r =
        run_actseq("dataset check " + q(dir / "ds") + " --golden " + q(dir / "ds" / golden) + " --write");
    expect_one_error_line(r, 2);
    EXPECT_NE(r.err.find("inside the input folder"), std::string::npos) << r.err;
  }
  EXPECT_EQ(slurp(dir / "ds" / "manifest.json"), manifest);
  EXPECT_EQ(run_actseq("dataset check " + q(dir / "ds") + " --golden " + q(dir / "g.json") + " --write").exit_code, 0);
}

TEST(CliHardeningDataset, ArgoverseBuildIntoItsRootIsRefused) {
  const ScratchDir dir;
  write_text(dir / "root" / "train" / "data" / "1.csv", slurp(fixture("scene_PIT.csv")));
  fs::create_directories(dir / "maps");
  fs::copy_file(fixture("pruned_argoverse_PIT_90001_vector_map.xml"),
                dir / "maps" / "pruned_argoverse_PIT_90001_vector_map.xml");
  for (const fs::path& out : {dir / "root", dir / "root" / "dataset", dir / "maps"}) {
    const CliResult r = run_actseq("dataset build --argoverse " + q(dir / "root") + " --maps " + q(dir / "maps") +
                                   " --quiet --out " + q(out));
    expect_one_error_line(r, 2);
  }
  EXPECT_FALSE(fs::exists(dir / "root" / "dataset"));
  EXPECT_FALSE(fs::exists(dir / "root" / "manifest.json"));
}

TEST(CliHardeningSim, RunFolderHoldingItsScenarioIsRefused) {
#ifndef ACTSEQ_TEST_HAVE_SUMO
  GTEST_SKIP() << "this build has no SUMO harness (no sim run)";
#endif
  const ScratchDir dir;
  fs::copy_file(std::string(TEST_DATA_DIR) + "/../../scenarios/intersection4.json", dir / "scenario.json");
  const std::string before = slurp(dir / "scenario.json");
  const CliResult run =
      run_actseq("sim run --quiet --scenario " + q(dir / "scenario.json") + " --out " + q(dir.path()));
  expect_one_error_line(run, 2);
  const CliResult exported =
      run_actseq("sim export-argoverse --quiet --scenario " + q(dir / "scenario.json") + " --out " + q(dir.path()));
  expect_one_error_line(exported, 2);
  EXPECT_EQ(slurp(dir / "scenario.json"), before);
}

// --- 2. a failed command leaves no state behind ----------------------------------------------------------------

TEST_F(CliHardening, LabelWhoseSummaryFailsLeavesNoLabels) {
  write_text(dir / "blocker", "a file where a folder should be\n");
  const CliResult fresh =
      run_actseq(label_inputs() + " --out " + q(dir / "labels.csv") + " --summary " + q(dir / "blocker" / "s.jsonl"));
  expect_one_error_line(fresh, 6);
  EXPECT_FALSE(fs::exists(dir / "labels.csv"));

  write_text(dir / "labels.csv", "previous labels\n");
  const CliResult over =
      run_actseq(label_inputs() + " --out " + q(dir / "labels.csv") + " --plot " + q(dir / "blocker" / "plots"));
  EXPECT_NE(over.exit_code, 0);
  EXPECT_EQ(slurp(dir / "labels.csv"), "previous labels\n");
  for (const auto& entry : fs::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
}

TEST_F(CliHardening, EmptyValuesAreRefusedByNameAndLongValidNamesAreWritten) {
  // --out '' used to stage in the working folder and fail late with a rename error (exit 6).
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--out", "label --map " + q(map) + " --tracks " + q(tracks) + " --out ''"},
      {"--tracks", "label --map " + q(map) + " --tracks '' --out " + q(dir / "labels.csv")},
      {"--map", "label --map '' --tracks " + q(tracks) + " --out " + q(dir / "labels.csv")}};
  for (const auto& [option, arguments] : cases) {
    const CliResult r = run_actseq(arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments << ": " << r.err;
    ASSERT_EQ(r.err_lines().size(), 1U) << r.err;
    EXPECT_NE(r.err.find(option + ": an empty value"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "labels.csv"));
  // Names up to NAME_MAX (255 bytes) are valid outputs: the temporary beside them must fit as well.
  for (const std::size_t length : {std::size_t{242}, std::size_t{255}}) {
    const fs::path out = dir / std::string(length, 'n');
    const CliResult r = run_actseq(label_inputs() + " --out " + q(out));
    EXPECT_EQ(r.exit_code, 0) << length << ": " << r.err;
    EXPECT_TRUE(fs::exists(out)) << length;
  }
}

TEST_F(CliHardening, KilledWritersTemporariesAreCleanedByTheNextWriter) {
  const fs::path stale = detail::temporary_name_for_writer(dir / "labels.csv", dead_pid(), 0, 0);
  write_text(stale, "half a file of a killed run");
  const fs::path lookalike = dir / ("labels.csv.tmp." + std::to_string(dead_pid()) + ".0");  // a user's file
  write_text(lookalike, "kept");
  const CliResult r = run_actseq(label_inputs() + " --out " + q(dir / "labels.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(lookalike));
}

TEST(CliHardeningDataset, StatsRefusesADamagedShardHeaderAsCheckDoes) {
  TempDir dir{"cli_harden_stats"};
  build_small_dataset(dir / "ds");
  fs::path shard;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "ds"))
    if (entry.path().extension() == ".bin" && entry.path().filename().string().starts_with("shard-"))
      shard = entry.path();
  ASSERT_FALSE(shard.empty());
  std::string bytes = slurp(shard);
  bytes[0] = 'X';  // the magic, outside every record's checksum
  std::ofstream(shard, std::ios::binary | std::ios::trunc) << bytes;
  const CliResult stats = run_actseq("dataset stats " + q(dir / "ds") + " --out " + q(dir / "stats"));
  expect_one_error_line(stats, 3);
  EXPECT_NE(stats.err.find("bad magic"), std::string::npos) << stats.err;
  EXPECT_FALSE(fs::exists(dir / "stats"));
}

TEST(CliHardeningDataset, ArgoverseBuildFailingItsInputChecksLeavesNoFolder) {
  const ScratchDir dir;
  write_text(dir / "root" / "train" / "data" / "1.csv", slurp(fixture("scene_PIT.csv")));
  fs::create_directories(dir / "maps");  // no maps in it
  const CliResult r = run_actseq("dataset build --argoverse " + q(dir / "root") + " --maps " + q(dir / "maps") +
                                 " --quiet --out " + q(dir / "ds"));
  expect_one_error_line(r, 2);
  EXPECT_FALSE(fs::exists(dir / "ds"));
}

TEST(CliHardeningSim, RunOverAnOlderRunReplacesItWhole) {
#ifndef ACTSEQ_TEST_HAVE_SUMO
  GTEST_SKIP() << "this build has no SUMO harness (no sim run)";
#endif
  const ScratchDir dir;
  const std::string scenario = std::string(TEST_DATA_DIR) + "/../../scenarios/intersection4.json";
  const std::string run = "sim run --quiet --duration 2 --scenario '" + scenario + "' --out " + q(dir / "run");
  ASSERT_EQ(run_actseq(run).exit_code, 0);
  write_text(dir / "run" / "sumo" / "stale.rou.xml", "from an older run\n");
  const CliResult again = run_actseq(run + " --seed 3");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(fs::exists(dir / "run" / "manifest.json"));
  EXPECT_FALSE(fs::exists(dir / "run" / "sumo" / "stale.rou.xml"));  // sumo/ matches the manifest
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1u);  // no staged folder left beside it
}

// --- 4. numbers have limits --------------------------------------------------------------------------------------

TEST_F(CliHardening, OutOfRangeNumbersAreUsageErrors) {
  const std::string out = " --out " + q(dir / "l.csv");
  const std::string scenario = std::string(TEST_DATA_DIR) + "/../../scenarios/intersection4.json";
  for (const std::string& command :
       {label_inputs() + out + " --threads 65537", label_inputs() + out + " --threads -1",
        label_inputs() + out + " --set lanes.candidate_radius_m=1e308",
        label_inputs() + out + " --set track.min_samples=10000000000",
        "map render " + q(map) + " --max-side 2000000000 --out " + q(dir / "m.png"),
        "map render " + q(map) + " --px-per-m 1e9 --out " + q(dir / "m.png"),
        "sim run --scenario '" + scenario + "' --seed -1 --out " + q(dir / "run"),
        "sim run --scenario '" + scenario + "' --seed 18446744073709551615 --out " + q(dir / "run"),
        "sim check-labeler --scenario '" + scenario + "' --seeds 1,1 --out " + q(dir / "check"),
        "sim check-labeler --scenario '" + scenario + "' --jobs 0 --out " + q(dir / "check"),
        "sim check-labeler --scenario '" + scenario + "' --noise 1e308 --out " + q(dir / "check"),
        "dataset build --sumo --scenario '" + scenario + "' --samples 10 --seed 4294967296 --out " + q(dir / "ds"),
        "dataset build --sumo --scenario '" + scenario + "' --samples 10 --max-runs 0 --out " + q(dir / "ds"),
        "sim export-argoverse --scenario '" + scenario + "' --seeds 1 --val-seeds 1 --out " + q(dir / "exp")}) {
    const CliResult r = run_actseq(command);
    expect_one_error_line(r, 2);
  }
  for (const char* name : {"l.csv", "m.png", "run", "check", "ds", "exp"}) EXPECT_FALSE(fs::exists(dir / name)) << name;
}

// --- 5. messages ---------------------------------------------------------------------------------------------------

TEST(CliHardeningMessages, ParseErrorsUseTheActseqFormatAndExitTwo) {
  expect_one_error_line(run_actseq("map info --no-such-option x"), 2);
  expect_one_error_line(run_actseq("map render"), 2);
  expect_one_error_line(run_actseq("no-such-command"), 2);
  expect_one_error_line(run_actseq(""), 2);
  const CliResult help = run_actseq("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("10 internal error"), std::string::npos) << help.out;
  EXPECT_EQ(run_actseq("map render --help").exit_code, 0);
}

TEST_F(CliHardening, HostileBytesAndHugeValuesAreEscapedAndCut) {
  const CliResult terminal =
      run_actseq(label_inputs() + " --out x --agents \"$(printf '\\033[2J\\a\\r\\nactseq: error: fake')\"");
  expect_one_error_line(terminal, 2);
  EXPECT_NE(terminal.err.find("\\x1b"), std::string::npos) << terminal.err;
  const CliResult huge = run_actseq(label_inputs() + " --out x --set lanes.x=" + std::string(100'000, 'v'));
  expect_one_error_line(huge, 2);
  EXPECT_LT(huge.err.size(), 1000u);
}

TEST_F(CliHardening, CannotWriteSaysWhy) {
  write_text(dir / "blocker", "x\n");
  const CliResult r = run_actseq(label_inputs() + " --out " + q(dir / "blocker" / "labels.csv"));
  expect_one_error_line(r, 6);
  EXPECT_NE(r.err.find("Not a directory"), std::string::npos) << r.err;
}

TEST_F(CliHardening, DoctypeGetsAClearMapMessage) {
  write_text(dir / "doctype.xml",
             "<?xml version=\"1.0\"?>\n<!DOCTYPE x [<!ENTITY e \"v\">]>\n<osm version=\"0.6\"/>\n");
  const CliResult named = run_actseq("map info " + q(dir / "doctype.xml"));
  expect_one_error_line(named, 3);
  EXPECT_NE(named.err.find("root element <osm>"), std::string::npos) << named.err;
  write_text(dir / "open.xml", "<!DOCTYPE net [<!ENTITY e \"v\">\n");
  const CliResult open = run_actseq("map info " + q(dir / "open.xml"));
  expect_one_error_line(open, 3);
  EXPECT_EQ(open.err.find("<>"), std::string::npos) << open.err;
}

TEST_F(CliHardening, NonUtf8PathsAndNumbersBeyondDoubleAreNamedNotInternalErrors) {
  // #24 class 6: eval records the dataset's path in metrics.json, and JSON cannot hold the byte 0xff.
  const fs::path root = dir / "av\xff";
  fs::create_directories(root / "train/data");
  fs::create_directories(dir / "maps");
  fs::copy_file(tracks, root / "train/data/1.csv");
  fs::copy_file(map, dir / "maps" / map.filename());
  const fs::path ds = dir / "ds\xff";
  ASSERT_EQ(
      run_actseq("dataset build --quiet --argoverse " + q(root) + " --maps " + q(dir / "maps") + " --out " + q(ds))
          .exit_code,
      0);
  const CliResult eval = run_actseq("eval --data " + q(ds) + " --split train --baseline random --train " + q(ds) +
                                    " --out " + q(dir / "ev"));
  expect_one_error_line(eval, 2);
  EXPECT_NE(eval.err.find("is not valid UTF-8"), std::string::npos) << eval.err;
  write_text(dir / "labeler.json", R"({"lanes": {"candidate_radius_m": 1e999}})");
  const CliResult huge =
      run_actseq(label_inputs() + " --out " + q(dir / "l.csv") + " --config " + q(dir / "labeler.json"));
  expect_one_error_line(huge, 3);
  EXPECT_NE(huge.err.find((dir / "labeler.json").string() + ": not valid JSON"), std::string::npos) << huge.err;
  EXPECT_NE(huge.err.find("number overflow parsing '1e999'"), std::string::npos) << huge.err;
}

TEST_F(CliHardening, DuplicateJsonKeysAreRefusedInConfigsAndScenarios) {
  write_text(dir / "labeler.json", R"({"lanes": {"candidate_radius_m": 5, "candidate_radius_m": 50}})");
  const CliResult config =
      run_actseq(label_inputs() + " --out " + q(dir / "l.csv") + " --config " + q(dir / "labeler.json"));
  expect_one_error_line(config, 3);
  EXPECT_NE(config.err.find("duplicate key 'candidate_radius_m' in 'lanes'"), std::string::npos) << config.err;
#ifdef ACTSEQ_TEST_HAVE_SUMO  // scenarios are read by sim run only
  write_text(dir / "scenario.json", R"({"name": "a", "name": "b", "duration_s": 10})");
  const CliResult scenario =
      run_actseq("sim run --quiet --scenario " + q(dir / "scenario.json") + " --out " + q(dir / "run"));
  expect_one_error_line(scenario, 3);
  EXPECT_NE(scenario.err.find("duplicate key 'name'"), std::string::npos) << scenario.err;
  EXPECT_FALSE(fs::exists(dir / "run"));
#endif
}

}  // namespace
}  // namespace actseq::test
