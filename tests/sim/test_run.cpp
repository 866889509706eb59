// Scenario runs end to end (a few simulated seconds), through the library and through the `actseq sim run` CLI.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/sim/libsumo_simulator.hpp"
#include "actseq/sim/run.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::sim {
namespace {

const std::filesystem::path scenario_dir = ACTSEQ_SCENARIO_DIR;

using test::ScratchDir;

SimulationRun run_intersection(const std::filesystem::path& dir, std::uint64_t seed, double duration_s) {
  const Scenario scenario = read_scenario(scenario_dir / "intersection4.json");
  RunOptions options;
  options.seed = seed;
  options.duration_s = duration_s;
  options.work_dir = dir / "sumo";
  LibsumoSimulator sumo;
  return run_scenario(scenario, options, sumo);
}

// What `actseq sim run` does: the run folder is built beside --out and replaces an older one as a whole.
TEST(SimRun, RunIntoReplacesAnOlderRunFolderWhole) {
  const ScratchDir dir("run_into");
  const std::filesystem::path out = dir / "run";
  std::filesystem::create_directories(out / "sumo");
  write_file_atomically(out / "sumo" / "stale.log", "an older run's");
  RunOptions options;
  options.seed = 3;
  options.duration_s = 5;
  const SimulationRun run = run_into(read_scenario(scenario_dir / "intersection4.json"), options, out);
  EXPECT_FALSE(std::filesystem::exists(out / "sumo" / "stale.log"));
  for (const char* file : {"tracks.csv", "truth.csv", "vehicles.csv", "map.net.xml", "manifest.json"})
    EXPECT_TRUE(std::filesystem::exists(out / file)) << file;
  EXPECT_TRUE(std::filesystem::exists(run.net_file)) << run.net_file;  // where the commit moved it
  EXPECT_EQ(run.draws.seed, 3u);
  std::size_t entries = 0;  // no staged folder left beside it
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1u);
}

TEST(SimRun, ShortIntersectionRunWritesConsistentFiles) {
  const ScratchDir dir("e2e");
  std::size_t progress_calls = 0;
  const Scenario scenario = read_scenario(scenario_dir / "intersection4.json");
  RunOptions options;
  options.duration_s = 30;
  options.work_dir = dir / "sumo";
  LibsumoSimulator sumo;
  const SimulationRun run = run_scenario(scenario, options, sumo, [&](const RunProgress& p) {
    ++progress_calls;
    EXPECT_LE(p.sim_time_s, p.end_s + 1e-9);
  });
  write_run(run, dir / "out");

  EXPECT_EQ(progress_calls, 30u);  // once per simulated second
  EXPECT_EQ(run.truth.steps, 300u);
  ASSERT_GT(run.truth.vehicles.size(), 2u);
  EXPECT_TRUE(run.engine_version.starts_with("SUMO ")) << run.engine_version;
  EXPECT_GE(run.draws.lane_change_duration_s, 2.0);
  EXPECT_LE(run.draws.lane_change_duration_s, 5.0);

  // Every lane in the truth is a lane of the map the run ships.
  const map::LaneGraph graph = map::read_sumo_net(dir / "out" / "map.net.xml");
  for (const VehicleTruth& v : run.truth.vehicles)
    for (const TruthSample& s : v.samples)
      ASSERT_TRUE(graph.find(run.truth.lane_id(s)).has_value()) << run.truth.lane_id(s);

  // The recording reads back as an Argoverse CSV with one track per vehicle that kept a sample.
  const data::Scene tracks = data::read_argoverse_csv(dir / "out" / "tracks.csv");
  EXPECT_EQ(tracks.tracks.size(), run.recording.tracks.size());
  EXPECT_EQ(tracks.city, "intersection4");

  const std::string truth_csv = read_file(dir / "out" / "truth.csv");
  EXPECT_TRUE(truth_csv.starts_with("TRACK_ID,TIMESTAMP,X,Y,LANE_ID,ACTION\n"));
  EXPECT_EQ(static_cast<std::size_t>(std::count(truth_csv.begin(), truth_csv.end(), '\n')),
            run.truth.sample_count() + 1);

  const auto manifest = nlohmann::json::parse(read_file(dir / "out" / "manifest.json"));
  EXPECT_EQ(manifest["scenario"], "intersection4");
  EXPECT_EQ(manifest["steps"], 300);
  EXPECT_EQ(manifest["vehicles"], run.truth.vehicles.size());
  EXPECT_EQ(manifest["truth_samples"], run.truth.sample_count());
  EXPECT_EQ(manifest["network_hash_fnv1a64"], network_hash(dir / "out" / "map.net.xml"));
  EXPECT_DOUBLE_EQ(manifest["lane_change_duration_s"].get<double>(), run.draws.lane_change_duration_s);
  // Every truth sample is recorded, dropped by the detector or outside a track's recorded span (driver behaviour).
  EXPECT_EQ(manifest["recording"]["samples"].get<std::size_t>() +
                manifest["recording"]["samples_dropped"].get<std::size_t>() +
                manifest["recording"]["samples_cut"].get<std::size_t>(),
            run.truth.sample_count());
  EXPECT_TRUE(manifest["noise"]["driver_behaviour"]["enabled"].get<bool>());
  EXPECT_EQ(manifest["not_labelable"]["uturn"], 0);  // the network has no turnarounds
}

TEST(SimRun, SameSeedSameRunOtherSeedOtherRun) {
  // Two sequential SUMO starts in one process (libsumo supports close + start); never two at once.
  const ScratchDir dir("determinism");
  const std::string first = format_truth_csv(run_intersection(dir / "a", 3, 20).truth);
  const SimulationRun again = run_intersection(dir / "b", 3, 20);
  EXPECT_EQ(first, format_truth_csv(again.truth));
  const SimulationRun other = run_intersection(dir / "c", 4, 20);
  EXPECT_NE(first, format_truth_csv(other.truth));
  EXPECT_NE(again.draws.lane_change_duration_s, other.draws.lane_change_duration_s);
}

TEST(SimRun, GeneratedNetworkScenarioRunsWithRandomTrips) {
  const ScratchDir dir("grid");
  const Scenario scenario = read_scenario(scenario_dir / "grid_town.json");
  RunOptions options;
  options.duration_s = 15;
  options.work_dir = dir / "sumo";
  LibsumoSimulator sumo;
  const SimulationRun run = run_scenario(scenario, options, sumo);
  EXPECT_GT(run.truth.vehicles.size(), 5u);
  EXPECT_TRUE(std::filesystem::exists(dir / "sumo" / "trips.rou.xml"));
  // netgenerate grids are axis-aligned: the run's network must have been rotated.
  EXPECT_GT(std::abs(std::remainder(run.draws.rotate_deg, 90.0)), 1.0);
}

TEST(SimRun, FlowOnAnEdgeTheNetworkLacksFailsBeforeSumo) {
  const ScratchDir dir("badflow");
  Scenario scenario = read_scenario(scenario_dir / "intersection4.json");
  scenario.flows[0].from = "NOT_AN_EDGE";
  RunOptions options;
  options.work_dir = dir;
  LibsumoSimulator sumo;
  try {
    run_scenario(scenario, options, sumo);
    FAIL() << "no error for an unknown edge";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'NOT_AN_EDGE'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(sumo.running());
}

TEST(SimRun, NetconvertFailureCarriesItsErrorLine) {
  const ScratchDir dir("badnodes");
  write_file_atomically(dir / "broken.nod.xml", "<nodes><node id=\"a\" x=\"0\"/></nodes>\n");  // no y
  Scenario scenario = read_scenario(scenario_dir / "intersection4.json");
  std::get<PlainNetwork>(scenario.network.source).nodes = dir / "broken.nod.xml";
  RunOptions options;
  options.work_dir = dir / "sumo";
  LibsumoSimulator sumo;
  try {
    run_scenario(scenario, options, sumo);
    FAIL() << "netconvert accepted a node without y";
  } catch (const ExternalError& e) {
    EXPECT_NE(std::string(e.what()).find("netconvert failed"), std::string::npos) << e.what();
  }
}

// ---- the CLI ----

struct CliResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

CliResult actseq_cli(const std::string& arguments) {
  const std::string command = std::string(ACTSEQ_BINARY) + " " + arguments + " 2>&1";
  CliResult result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr) result.output += buffer.data();
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(SimCli, RunWritesTheOutputFolderAndReportsProgress) {
  const ScratchDir dir("cli_ok");
  const CliResult r = actseq_cli("sim run --scenario " + (scenario_dir / "intersection4.json").string() +
                                 " --duration 5 --seed 2 --noise 0.5 --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("sim: t=5/5 s"), std::string::npos) << r.output;
  for (const char* file : {"tracks.csv", "truth.csv", "vehicles.csv", "map.net.xml", "manifest.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / file)) << file;
  const auto manifest = nlohmann::json::parse(read_file(dir / "out" / "manifest.json"));
  EXPECT_EQ(manifest["seed"], 2);
  EXPECT_DOUBLE_EQ(manifest["noise"]["position_sigma_m"].get<double>(), 0.5);
}

TEST(SimCli, BrokenScenarioIsOneLineInputError) {
  const ScratchDir dir("cli_broken");
  write_file_atomically(dir / "broken.json", "{\n  \"name\": \"x\",\n  oops\n}\n");
  const CliResult r =
      actseq_cli("sim run --scenario " + (dir / "broken.json").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_EQ(lines(r.output), 1u) << r.output;
  EXPECT_TRUE(r.output.starts_with("actseq: error: ")) << r.output;
  EXPECT_NE(r.output.find("broken.json:3"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "manifest.json"));
}

// intersection4.json copied elsewhere: its relative network paths made absolute.
std::string relocated_intersection_scenario() {
  std::string text = read_file(scenario_dir / "intersection4.json");
  const std::string relative = "\"networks/";
  for (std::size_t at = text.find(relative); at != std::string::npos; at = text.find(relative, at + 1))
    text.replace(at + 1, relative.size() - 1, (scenario_dir / "networks").string() + "/");
  return text;
}

TEST(SimCli, MissingNetworkIsOneLineInputError) {
  const ScratchDir dir("cli_nonet");
  std::string text = relocated_intersection_scenario();
  const std::string edges = (scenario_dir / "networks" / "intersection4.edg.xml").string();
  text.replace(text.find(edges), edges.size(), (dir / "missing.edg.xml").string());
  write_file_atomically(dir / "nonet.json", text);
  const CliResult r =
      actseq_cli("sim run --scenario " + (dir / "nonet.json").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_EQ(lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("missing.edg.xml not found"), std::string::npos) << r.output;
}

TEST(SimCli, SumoErrorIsOneLineExternalError) {
  const ScratchDir dir("cli_sumo");
  std::string text = relocated_intersection_scenario();
  const std::string anchor = "\"vehicle_types\"";
  text.insert(text.find(anchor), "\"sumo_options\": [\"--no-such-sumo-option\", \"1\"],\n  ");
  write_file_atomically(dir / "badopt.json", text);
  const CliResult r = actseq_cli("sim run --scenario " + (dir / "badopt.json").string() + " --out " +
                                 (dir / "out").string() + " --quiet");
  EXPECT_EQ(r.exit_code, 7) << r.output;
  EXPECT_EQ(lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("SUMO failed to start"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no-such-sumo-option"), std::string::npos) << r.output;
}

TEST(SimCli, TwoRunsInParallelProcessesMatchARunAlone) {
  // libsumo is a singleton per process, so parallel simulations are parallel processes: they must not interfere.
  const ScratchDir dir("cli_parallel");
  const std::string run = std::string(ACTSEQ_BINARY) + " sim run --quiet --duration 10 --seed 5 --scenario " +
                          (scenario_dir / "intersection4.json").string() + " --out ";
  const std::string both = run + (dir / "a").string() + " & " + run + (dir / "b").string() + " & wait";
  ASSERT_EQ(std::system(both.c_str()), 0);
  const CliResult alone = actseq_cli("sim run --quiet --duration 10 --seed 5 --scenario " +
                                     (scenario_dir / "intersection4.json").string() + " --out " + (dir / "c").string());
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  const std::string truth = read_file(dir / "c" / "truth.csv");
  EXPECT_GT(lines(truth), 10u);
  EXPECT_EQ(read_file(dir / "a" / "truth.csv"), truth);
  EXPECT_EQ(read_file(dir / "b" / "truth.csv"), truth);
  EXPECT_EQ(read_file(dir / "a" / "tracks.csv"), read_file(dir / "c" / "tracks.csv"));
}

TEST(SimCli, HelpListsTheOutputs) {
  const CliResult r = actseq_cli("sim run --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* word : {"--scenario", "--seed", "--duration", "--noise", "--out", "truth.csv", "manifest.json"})
    EXPECT_NE(r.output.find(word), std::string::npos) << word;
}

}  // namespace
}  // namespace actseq::sim
