// Runs one scenario over several seeds, each in its own `actseq sim run` process (libsumo is a singleton).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/track.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::pipeline {

struct SimBatchOptions {
  std::filesystem::path actseq_binary;  // the CLI to spawn (usually /proc/self/exe)
  std::filesystem::path scenario;
  std::vector<std::uint64_t> seeds;
  std::optional<double> duration_s;
  unsigned jobs = 2;  // processes at once
  bool quiet = false;

  void validate() const;  // throws ConfigError
};

// Noise-free runs into `work_dir/seed-<S>/`. A run folder that already holds a manifest.json is reused (resume).
// Throws ExternalError naming the seed and quoting the child's last error line when a run fails.
std::vector<std::filesystem::path> run_seeds(const SimBatchOptions& options, const std::filesystem::path& work_dir);

// One vehicle's noise-free truth as read back from a run folder.
struct VehicleTruthSteps {
  std::string id;
  bool labelable = false;
  std::string reason;                      // why not (SUMO truth: uturn, teleport, unknown_lane)
  std::vector<data::TrackSample> samples;  // vehicle centre, noise-free
  std::vector<data::Action> actions;       // one per sample (empty when not labelable)
};

struct TruthRun {
  std::filesystem::path dir;
  std::uint64_t seed = 0;
  std::uint64_t noise_seed = 0;
  std::string scenario_name;
  double lane_change_duration_s = 0;  // SUMO's --lanechange.duration of this run
  map::LaneGraph graph;
  std::vector<VehicleTruthSteps> vehicles;

  data::Scene noise_free_scene() const;  // vehicle order, OTHERS, city = scenario name
};

// Reads truth.csv, vehicles.csv, map.net.xml and manifest.json of a `sim run` folder; InputError on bad files.
TruthRun read_truth_run(const std::filesystem::path& dir);

}  // namespace actseq::pipeline
