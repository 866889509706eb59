// SUMO dataset builds and the Argoverse export, with real simulations (label `sumo`): the intersection scenario
// for 60 s per run keeps each test within seconds. The simulations run in `actseq sim run` child processes.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/pipeline/dataset_build_argoverse.hpp"
#include "actseq/studies/argoverse_export.hpp"
#include "actseq/studies/dataset_build_sumo.hpp"
#include "cli_runner.hpp"
#include "dataset_build_fixtures.hpp"

extern char** environ;

namespace actseq::studies {
namespace {

namespace fs = std::filesystem;
using data::Action;

const fs::path kScenario = fs::path(ACTSEQ_SCENARIO_DIR) / "intersection4.json";

SumoBuildOptions small_build(const fs::path& out) {
  SumoBuildOptions o;
  o.scenarios = {kScenario};
  o.train_samples = 1;  // one round: one run per split
  o.split = {1, 1, 1};
  o.duration_s = 60;
  o.out = out;
  o.quiet = true;
  return o;
}

TEST(SumoDatasetBuild, SplitsByRunWithTruthBesideTheLabels) {
  const test::ScratchDir scratch("sumo-split");
  const fs::path& dir = scratch.path();
  const SumoBuildReport report = build_sumo_dataset(small_build(dir / "out"));
  EXPECT_EQ(report.units, 3u);
  const data::DatasetReader dataset(dir / "out");
  ASSERT_EQ(dataset.splits(), (std::vector<std::string>{"train", "val", "test"}));

  std::map<std::string, std::set<std::string>> scenes;
  std::uint64_t steps = 0, agree = 0;
  for (const std::string& split : dataset.splits()) {
    EXPECT_GT(dataset.size(split), 10u) << split;
    dataset.for_each(split, [&](const data::Sample& s) {
      scenes[split].insert(s.scene);
      ASSERT_TRUE(s.truth_labels);
      ASSERT_EQ(s.truth_labels->size(), 30u);
      for (std::size_t k = 0; k < 30; ++k, ++steps) agree += s.future_labels[k] == (*s.truth_labels)[k];
      EXPECT_NO_THROW(dataset.map_path(s.map_key));
    });
  }
  // Run r of the pattern (1 train, 1 val, 1 test) is seed 1 + r; each run is one scene in one split only.
  EXPECT_EQ(scenes["train"], (std::set<std::string>{"intersection4/seed-1"}));
  EXPECT_EQ(scenes["val"], (std::set<std::string>{"intersection4/seed-2"}));
  EXPECT_EQ(scenes["test"], (std::set<std::string>{"intersection4/seed-3"}));
  // The labels are the labeler's on noisy tracks, so they are close to SUMO's truth but not copies of it.
  EXPECT_GT(static_cast<double>(agree) / static_cast<double>(steps), 0.8);

  // The mining report: maneuver windows all kept, a fraction of cruise ones, shares with and without mining.
  const auto mining = read_mining_json(dir / "out" / "mining.json");
  const MiningCounts& train = mining.at("train");
  EXPECT_EQ(train.runs, 1u);
  EXPECT_EQ(train.labelable, train.kept_maneuver + train.kept_cruise + train.mined_out);
  EXPECT_EQ(train.kept_maneuver + train.kept_cruise, dataset.size("train"));
  EXPECT_GT(train.mined_out, 0u);
  EXPECT_EQ(train.windows, train.labelable + train.excluded);
  EXPECT_FALSE(fs::exists(dir / "out" / ".work"));  // runs and stage are removed once the dataset is final
}

// Each run's traffic-light states are stored beside its map (OUT/signals/<map key>.csv, in the manifest with their
// checksum, not in the content hash). That recording them changes no sample byte is checked where it could happen,
// in the simulation (test_signals.cpp: the same truth and recording with and without them), and in the folder
// (test_dataset_signals.cpp: the same index and content hash with and without the side files).
TEST(SumoDatasetBuild, EachRunsSignalStatesAreStoredBesideItsMap) {
  const test::ScratchDir scratch("sumo-signals");
  build_sumo_dataset(small_build(scratch.path() / "out"));
  const data::DatasetReader dataset(scratch.path() / "out");
  ASSERT_TRUE(dataset.has_signals());
  ASSERT_EQ(dataset.manifest().signals.size(), 3U);  // one per run, like the maps
  for (const data::MapEntry& map : dataset.manifest().maps) {
    const std::optional<data::SignalRecord> record = dataset.signals(map.key);
    ASSERT_TRUE(record) << map.key;
    const data::SignalTimeline timeline(*record);
    // intersection4's one junction C: its 12 links (3 lanes x 4 approaches, turns included) each have a junction lane.
    EXPECT_GE(timeline.lane_ids().size(), 12U) << map.key;
    for (const std::string& lane : timeline.lane_ids()) EXPECT_TRUE(lane.starts_with(":C_")) << lane;
    EXPECT_TRUE(fs::exists(scratch.path() / "out" / "signals" / (map.key + ".csv")));
  }
  EXPECT_NO_THROW(dataset.verify());
}

// The scenario's own driver_behaviour object decides the recording's drivers, as in `sim run`: a scenario that
// switches it off gives the dataset of --no-driver-behaviour (it gave the default one, the object ignored).
TEST(SumoDatasetBuild, TheScenariosDriverBehaviourIsTheRecordings) {
  const test::ScratchDir scratch("sumo-drivers");
  const fs::path& dir = scratch.path();
  fs::copy(kScenario.parent_path() / "networks", dir / "networks", fs::copy_options::recursive);
  nlohmann::json scenario = nlohmann::json::parse(read_file(kScenario));
  scenario["driver_behaviour"] = {{"enabled", false}};
  write_file_atomically(dir / "no_drivers.json", scenario.dump(2));

  SumoBuildOptions by_scenario = small_build(dir / "by_scenario");
  by_scenario.scenarios = {dir / "no_drivers.json"};
  build_sumo_dataset(by_scenario);
  SumoBuildOptions by_switch = small_build(dir / "by_switch");
  by_switch.noise.driver.enabled = false;
  build_sumo_dataset(by_switch);
  build_sumo_dataset(small_build(dir / "default"));

  // The samples (shards, index, maps, mining), not the files that name the scenario file or hold times.
  const auto samples_of = [](const fs::path& out) {
    auto files = test::folder_contents(out);
    std::erase_if(files, [](const auto& f) {
      return f.first == "build_report.json" || f.first == "manifest.json" || f.first == "build.json";
    });
    return files;
  };
  const auto by_scenario_samples = samples_of(dir / "by_scenario");
  ASSERT_GT(by_scenario_samples.size(), 3u);
  EXPECT_TRUE(by_scenario_samples == samples_of(dir / "by_switch"));  // (EXPECT_EQ would print megabytes)
  EXPECT_FALSE(by_scenario_samples == samples_of(dir / "default"));
}

TEST(SumoDatasetBuild, ResumeAfterAnInterruptionGivesTheSameBytesForAnyJobCount) {
  const test::ScratchDir scratch("sumo-resume");
  const fs::path& dir = scratch.path();
  SumoBuildOptions clean = small_build(dir / "clean");
  clean.jobs = 2;
  clean.threads = 2;
  build_sumo_dataset(clean);

  SumoBuildOptions resumed = small_build(dir / "resumed");
  resumed.jobs = 1;
  resumed.threads = 1;
  struct Interrupt {};
  EXPECT_THROW(build_sumo_dataset(resumed,
                                  [](const pipeline::BuildProgress& p) {
                                    if (p.stage == "label") throw Interrupt{};  // after the first labeled run
                                  }),
               Interrupt);
  EXPECT_FALSE(fs::exists(dir / "resumed" / "manifest.json"));
  const SumoBuildReport report = build_sumo_dataset(resumed);
  EXPECT_EQ(report.runs_labeled, 2u);  // the first run was staged before the interruption
  auto a = test::folder_contents(dir / "clean");
  auto b = test::folder_contents(dir / "resumed");
  const auto drop_report = [](auto& files) {  // build_report.json holds times: not part of the dataset
    std::erase_if(files, [](const auto& f) { return f.first == "build_report.json"; });
  };
  drop_report(a);
  drop_report(b);
  EXPECT_EQ(a, b);

  // Asking for the same build again does nothing; asking with other options is refused before simulating.
  EXPECT_TRUE(build_sumo_dataset(resumed).already_built);
  SumoBuildOptions other = resumed;
  other.mining.cruise_keep_fraction = 0.5;
  EXPECT_THROW(build_sumo_dataset(other), ConfigError);
}

// A real kill: the build (and its `sim run` children, same process group) gets SIGKILL once the first run is
// staged; the rerun of the same command finishes the dataset, byte-identical to an uninterrupted build.
TEST(SumoDatasetBuild, CommandKilledMidwayResumesToTheSameDataset) {
  const test::ScratchDir scratch("sumo-kill");
  const fs::path& dir = scratch.path();
  const auto command = [&](const fs::path& out, const std::string& jobs) {
    return std::vector<std::string>{ACTSEQ_BINARY, "dataset", "build",     "--sumo", "--scenario", kScenario.string(),
                                    "--duration",  "60",      "--split",   "1,1,1",  "--samples",  "1",
                                    "--jobs",      jobs,      "--threads", jobs,     "--quiet",    "--out",
                                    out.string()};
  };
  std::vector<std::string> args = command(dir / "killed", "1");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);  // its own group: the kill reaches the simulations it spawned
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&files, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &files, &attr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attr);
  const fs::path first_shard = dir / "killed" / ".work" / "stage" / "train" / "shard-000000.bin";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(first_shard) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the build ended before it could be killed";
  ASSERT_TRUE(fs::exists(first_shard));
  EXPECT_FALSE(fs::exists(dir / "killed" / "manifest.json"));

  const auto run = [](std::vector<std::string> a) {
    std::string line;
    for (std::size_t i = 1; i < a.size(); ++i) line += "'" + a[i] + "' ";
    return test::run_actseq(line);
  };
  const test::CliResult resumed = run(command(dir / "killed", "1"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const test::CliResult clean = run(command(dir / "clean", "2"));
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  auto a = test::folder_contents(dir / "killed");
  auto b = test::folder_contents(dir / "clean");
  for (auto* files_of : {&a, &b})
    std::erase_if(*files_of, [](const auto& f) { return f.first == "build_report.json"; });
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "the resumed dataset differs from the clean one";
}

// Parent pid and start time of a running process (nullopt once it is gone or a zombie, which runs no more).
std::optional<std::pair<pid_t, std::string>> process_stat(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return std::nullopt;
  const std::size_t close = line.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream fields(line.substr(close + 2));  // state ppid pgrp ... starttime (field 22)
  const std::vector<std::string> f{std::istream_iterator<std::string>(fields), {}};
  if (f.size() < 20 || f[0] == "Z") return std::nullopt;
  return std::pair{static_cast<pid_t>(std::stoi(f[1])), f[19]};
}

// Processes below `root` now, each with its start time so that a reused pid is not mistaken for it.
std::map<pid_t, std::string> descendants(pid_t root) {
  std::map<pid_t, std::pair<pid_t, std::string>> all;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    if (const auto stat = process_stat(std::stoi(name))) all[std::stoi(name)] = *stat;
  }
  std::map<pid_t, std::string> out;
  for (const auto& [pid, stat] : all)
    for (pid_t p = stat.first; p > 0; p = all.contains(p) ? all.at(p).first : 0)
      if (p == root) {
        out[pid] = stat.second;
        break;
      }
  return out;
}

// `actseq dataset build --sumo` into `out` in its own process group (so that the test can always clean up).
// A build that runs until it is killed (a million samples): the tests below stop it themselves, and a short one
// could end before the second build of the lock test starts (the light actseq starts in 0.2 s).
pid_t start_build(const fs::path& out) {
  std::vector<std::string> args{ACTSEQ_BINARY, "dataset", "build",   "--sumo", "--scenario", kScenario.string(),
                                "--duration",  "600",     "--split", "1,1,1",  "--samples",  "1000000",
                                "--jobs",      "2",       "--quiet", "--out",  out.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&files, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &files, &attr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attr);
  return pid;
}

// A supervisor's SIGTERM reaches the build only, not its process group: the build takes its simulations (and their
// SUMO tools) down with it and dies of the signal.
TEST(SumoDatasetBuild, SigtermToTheBuildAloneLeavesNoSimulationRunning) {
  const test::ScratchDir scratch("sumo-sigterm");
  const pid_t build = start_build(scratch / "out");
  std::map<pid_t, std::string> seen;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::optional<std::chrono::steady_clock::time_point> both_running;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto now = descendants(build);
    seen.insert(now.begin(), now.end());
    if (!both_running && now.size() >= 2) both_running = std::chrono::steady_clock::now();
    if (both_running && std::chrono::steady_clock::now() - *both_running > std::chrono::milliseconds(300)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(both_running) << "the build never ran two simulations at once";
  ::kill(build, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(build, &status, 0), build);
  std::vector<pid_t> survivors;  // still running, under whatever parent adopted them
  for (const auto& [pid, start] : seen)
    if (const auto stat = process_stat(pid); stat && stat->second == start) survivors.push_back(pid);
  ::kill(-build, SIGKILL);  // whatever the result, nothing of this test keeps running
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM)
      << "exit status " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  EXPECT_TRUE(survivors.empty()) << survivors.size() << " of " << seen.size() << " children outlived the build";
  EXPECT_FALSE(fs::exists(scratch / "out" / "manifest.json"));
}

TEST(SumoDatasetBuild, ASecondBuildIntoTheSameFolderIsToldWhichProcessIsBuildingIt) {
  const test::ScratchDir scratch("sumo-lock");
  const pid_t first = start_build(scratch / "out");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  // Until the lock file holds the first build's pid (it is created, locked, then written: under load a second
  // build started in between was told "pid (unknown)").
  const auto lock_holds_a_pid = [&] {
    std::error_code ec;
    return fs::file_size(scratch / "out" / ".lock", ec) > 0 && !ec;
  };
  while (!lock_holds_a_pid() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const test::CliResult second =
      test::run_actseq("dataset build --sumo --scenario " + kScenario.string() +
                       " --duration 60 --split 1,1,1 --samples 1 --quiet --out " + (scratch / "out").string());
  ::kill(-first, SIGKILL);
  ::waitpid(first, nullptr, 0);
  EXPECT_EQ(second.exit_code, 2) << second.err;
  EXPECT_NE(second.err.find("is being built by pid " + std::to_string(first)), std::string::npos) << second.err;
}

TEST(ArgoverseExport, WritesTheArgoverseLayoutThatTheArgoverseBuildReads) {
  const test::ScratchDir scratch("export");
  const fs::path& dir = scratch.path();
  ArgoverseExportOptions o;
  o.scenario = kScenario;
  o.out = dir / "av1";
  o.train_seeds = {1};
  o.val_seeds = {2};
  o.test_seeds = {3};
  o.duration_s = 60;
  o.quiet = true;
  fs::create_directories(o.out / "train" / "data");  // an older export's file: ROOT is replaced as a whole
  write_file_atomically(o.out / "train" / "data" / "999999.csv", "stale");
  const ArgoverseExportReport report = export_argoverse(o);
  EXPECT_FALSE(fs::exists(o.out / "train" / "data" / "999999.csv"));
  ASSERT_GT(report.files.at("train"), 5u);
  ASSERT_GT(report.files.at("test_obs"), 5u);
  EXPECT_EQ(report.map_files, (std::vector<std::string>{"pruned_argoverse_INTERSECTIONB_1_vector_map.xml",
                                                        "pruned_argoverse_INTERSECTIONC_2_vector_map.xml",
                                                        "pruned_argoverse_INTERSECTIOND_3_vector_map.xml"}));

  // Every file: one AGENT, 5 s (2 s in test_obs), the city of its run's map.
  for (const auto& [split, city, max_samples] :
       {std::tuple{"train", "INTERSECTIONB", 51u}, std::tuple{"test_obs", "INTERSECTIOND", 21u}}) {
    const auto files = pipeline::list_argoverse_files(o.out / split / "data");
    ASSERT_EQ(files.size(), report.files.at(split));
    const data::Scene scene = data::read_argoverse_csv(files.front());
    EXPECT_EQ(scene.city, city);
    ASSERT_TRUE(scene.focal());
    const data::Track& agent = scene.track(*scene.focal());
    EXPECT_LE(agent.samples.size(), max_samples);
    EXPECT_GE(agent.samples.size(), max_samples - 5);  // noise drops a few samples
    for (const auto& t : scene.tracks) EXPECT_LE(t.duration_s(), (max_samples - 1) * 0.1 + 0.06);
  }
  const map::LoadedMap loaded = map::read_map(o.out / "map_files" / report.map_files[0]);
  EXPECT_EQ(loaded.city, "INTERSECTIONB");
  EXPECT_GT(loaded.graph.size(), 10u);
  const std::string truth = read_file(o.out / "train" / "agent_truth.csv");
  EXPECT_EQ(truth.substr(0, truth.find('\n')), "FILE,TRACK_ID,T0,LABELABLE,ACTIONS");
  EXPECT_FALSE(fs::exists(o.out / ".runs"));

  pipeline::ArgoverseBuildOptions build;
  build.root = o.out;
  build.maps_dir = o.out / "map_files";
  build.out = dir / "dataset";
  const pipeline::ArgoverseBuildReport built = pipeline::build_argoverse_dataset(build);
  EXPECT_EQ(built.test_obs_files, report.files.at("test_obs"));
  const data::DatasetReader dataset(dir / "dataset");
  EXPECT_GT(dataset.size("train"), report.files.at("train") / 2);  // most windows are labelable
}

}  // namespace
}  // namespace actseq::studies
