// Detector-like noise for recordings: white position noise, a slowly drifting bias, dropped samples. Seeded.
#pragma once

#include <cstdint>

#include "actseq/data/track.hpp"

namespace actseq::sim {

// Defaults: 0.3 m white noise (DESIGN.md); a 0.2 m bias that wanders with a 10 s time constant, like a
// detector's slowly changing offset; 2 % of samples lost at random. All zero = a noise-free copy.
struct NoiseParams {
  double position_sigma_m = 0.3;     // white Gaussian noise per axis, per sample
  double bias_sigma_m = 0.2;         // stationary std of the bias per axis (Ornstein-Uhlenbeck process)
  double bias_time_constant_s = 10;  // correlation time of the bias
  double drop_probability = 0.02;    // each sample independently lost (first samples of a track included)

  void validate() const;  // throws ConfigError
};

struct NoiseReport {
  std::size_t samples_in = 0;
  std::size_t samples_dropped = 0;
  std::size_t tracks_lost = 0;  // tracks whose every sample was dropped (they are left out)
};

// Returns the noisy recording of `truth` (same track order, dropped samples removed, empty tracks left out).
// Each track has its own random stream derived from `seed` and the track id, so a track's noise does not depend
// on which other vehicles exist. The truth itself is never modified.
data::Scene apply_noise(const data::Scene& truth, const NoiseParams& params, std::uint64_t seed,
                        NoiseReport* report = nullptr);

}  // namespace actseq::sim
