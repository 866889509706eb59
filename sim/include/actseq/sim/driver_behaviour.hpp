// Driver behaviour SUMO does not simulate, added to a recording in the lane frame: in-lane wander, corner cutting
// in junctions, and tracks that a detector starts and stops seeing anywhere. The truth is never changed.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "actseq/data/track.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::sim {

struct GroundTruth;

// Defaults (DESIGN.md, "Noise model for recordings"; scenarios/README.md explains each):
// - wander: the lateral offset from SUMO's path is a sum of 3 sinusoids over the distance driven, with wavelengths
//   drawn in [80, 250] m (5.7-18 s at 50 km/h; a queued car does not wander) and random phases, each of amplitude
//   A / sqrt(3), so it has the rms of one sinusoid of amplitude A (A / sqrt(2)) and never exceeds sqrt(3) A; A is
//   drawn per track in [0.2, 0.5] m (lane-keeping studies report 0.15-0.35 m rms);
// - corner cutting: on a junction lane that turns left or right the path is pulled towards the inside of the turn
//   by f * sagitta * sin(pi s / length) (zero where the lane starts and ends, largest half-way), f drawn per track
//   in [0.1, 0.4], at most 1.5 m;
// - cuts: with probability 0.3 the recording starts at a time drawn uniformly over the track, and independently
//   with probability 0.3 it ends at a time drawn uniformly over the rest, never leaving less than 2 s;
// - the offset vector (wander + cut, along the lane normal) is averaged over 1 s, so it does not jump where the
//   lane id flips (a lane change, a junction's entry) or where the lane's direction has a kink.
struct DriverBehaviourParams {
  bool enabled = true;  // false: the recording follows SUMO's path and covers every step (the old recordings)

  double wander_amplitude_min_m = 0.2;  // per-track amplitude A, drawn uniformly in [min, max]
  double wander_amplitude_max_m = 0.5;
  double wander_wavelength_min_m = 80;  // each of the 3 components' wavelength, drawn uniformly in [min, max]
  double wander_wavelength_max_m = 250;

  double corner_cut_fraction_min = 0.1;  // per-track share f of a turning junction lane's sagitta, in [min, max]
  double corner_cut_fraction_max = 0.4;
  double corner_cut_max_m = 1.5;  // cap on the pull towards the inside

  double cut_start_probability = 0.3;  // the recording starts at a random time
  double cut_end_probability = 0.3;    // the recording ends at a random time
  double min_recorded_s = 2.0;         // a cut never leaves less than this (shorter tracks are not cut)

  double smoothing_s = 1.0;  // width of the moving average of the offset vector; 0 = none

  void validate() const;  // throws ConfigError naming the parameter
};

// Parameter names as the scenario JSON ("driver_behaviour": {...}) and `--driver key=value` spell them: the
// member names above. `enabled` takes true / false, the others numbers. Unknown keys and bad values are
// ConfigErrors naming the key (the ranges are checked by validate()).
void set_driver_behaviour_param(DriverBehaviourParams& params, std::string_view key, double value);
void set_driver_behaviour_param(DriverBehaviourParams& params, std::string_view key, bool value);
void apply_driver_behaviour_override(DriverBehaviourParams& params, std::string_view assignment);  // "key=value"

// The truth lane of each sample of one track (graph index; nullopt where the lane is not in the graph).
using TrackLanes = std::vector<std::optional<map::LaneIndex>>;

struct DriverBehaviourReport {
  std::size_t tracks_cut_at_start = 0;
  std::size_t tracks_cut_at_end = 0;
  std::size_t samples_cut = 0;  // samples outside the recorded span of their track
};

// Returns the recording of `clean` (vehicle centres on SUMO's path) as people drive it; `lanes[k]` holds the truth
// lane of every sample of `clean.tracks[k]`. Same track order and ids; every sample keeps its timestamp, those cut
// away are removed. Each track has its own random streams from `seed` and its id, so the same seed gives the same
// bytes and a track does not depend on the others. Disabled params give an exact copy. Throws ConfigError for bad
// params and InternalError when `lanes` does not match `clean`.
data::Scene apply_driver_behaviour(const data::Scene& clean, const std::vector<TrackLanes>& lanes,
                                   const map::LaneGraph& graph, const DriverBehaviourParams& params, std::uint64_t seed,
                                   DriverBehaviourReport* report = nullptr);

// The truth lane of every sample of every vehicle of `truth` in `graph` (SUMO lane ids are the external ids),
// parallel to truth.as_scene().
std::vector<TrackLanes> truth_lanes(const GroundTruth& truth, const map::LaneGraph& graph);

// Largest distance of a lane's centerline from the chord between its ends (0 for a straight lane).
double sagitta_m(const map::Lane& lane);

}  // namespace actseq::sim
