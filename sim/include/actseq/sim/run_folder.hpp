// Reading a run folder back (the writer is write_run in run.hpp): the noise-free truth of every vehicle.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/track.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/sim/noise.hpp"

namespace actseq::sim {

// One vehicle's noise-free truth as read back from a run folder.
struct VehicleTruthSteps {
  std::string id;
  bool labelable = false;
  std::string reason;                      // why not (SUMO truth: uturn, teleport, unknown_lane)
  std::vector<data::TrackSample> samples;  // vehicle centre, noise-free
  std::vector<data::Action> actions;       // one per sample (empty when not labelable)
  TrackLanes lanes;                        // the truth lane of each sample in TruthRun::graph (nullopt: not in it)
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
  // What `actseq sim run` records with these noise params: driver behaviour, then noise (make_recording).
  data::Scene recording(const NoiseParams& noise, std::uint64_t seed) const;
  std::vector<TrackLanes> truth_lanes() const;  // parallel to noise_free_scene()
};

// Reads truth.csv, vehicles.csv, map.net.xml and manifest.json of a run folder; InputError on bad files.
TruthRun read_truth_run(const std::filesystem::path& dir);

}  // namespace actseq::sim
