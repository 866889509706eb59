// The recording model: driver behaviour SUMO does not simulate (driver_behaviour.hpp), then detector-like noise
// (white position noise, a slowly drifting bias, dropped samples). Seeded.
#pragma once

#include <cstdint>
#include <vector>

#include "actseq/data/track.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/sim/driver_behaviour.hpp"

namespace actseq::sim {

// Defaults: 0.3 m white noise (DESIGN.md); a 0.2 m bias that wanders with a 10 s time constant, like a
// detector's slowly changing offset; 2 % of samples lost at random. All zero = a noise-free copy.
struct NoiseParams {
  double position_sigma_m = 0.3;     // white Gaussian noise per axis, per sample
  double bias_sigma_m = 0.2;         // stationary std of the bias per axis (Ornstein-Uhlenbeck process)
  double bias_time_constant_s = 10;  // correlation time of the bias
  double drop_probability = 0.02;    // each sample independently lost (first samples of a track included)
  DriverBehaviourParams driver;      // wander, corner cutting, cut tracks (on by default; used by make_recording)

  void validate() const;  // throws ConfigError
};

struct NoiseReport {
  std::size_t samples_in = 0;
  std::size_t samples_dropped = 0;
  std::size_t tracks_lost = 0;   // tracks whose every sample was dropped (they are left out)
  DriverBehaviourReport driver;  // samples and tracks cut before the noise (make_recording only)
};

// Returns the noisy recording of `truth` (same track order, dropped samples removed, empty tracks left out): the
// detector noise only (params.driver is not used here: it needs the lanes, see make_recording).
// Each track has its own random stream derived from `seed` and the track id, so a track's noise does not depend
// on which other vehicles exist. The truth itself is never modified.
data::Scene apply_noise(const data::Scene& truth, const NoiseParams& params, std::uint64_t seed,
                        NoiseReport* report = nullptr);

// The recording a detector makes of `clean` (noise-free vehicle centres; `lanes[k]` the truth lane of each sample of
// track k): apply_driver_behaviour(params.driver), then apply_noise, both seeded by `seed`. With params.driver
// disabled it is exactly apply_noise(clean, params, seed).
data::Scene make_recording(const data::Scene& clean, const std::vector<TrackLanes>& lanes, const map::LaneGraph& graph,
                           const NoiseParams& params, std::uint64_t seed, NoiseReport* report = nullptr);

}  // namespace actseq::sim
