// The detector noise of one track, sample by sample: what apply_noise does to each track and what the online
// recording (online_recording.cpp) does as samples arrive, so both give the same numbers for the same track.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string_view>

#include "actseq/data/track.hpp"
#include "actseq/sim/noise.hpp"
#include "random_streams.hpp"

namespace actseq::sim::detail {

class TrackNoise {
 public:
  // `params` must be valid; the stream is the track's own (noise_stream_seed), independent of other tracks.
  TrackNoise(const NoiseParams& params, std::uint64_t seed, std::string_view track_id)
      : params_(params), rng_(noise_stream_seed(seed, track_id)), dropped_(params.drop_probability) {
    // The bias starts from its stationary distribution, then follows the exact OU update over each time gap.
    bias_x_ = params_.bias_sigma_m * standard_normal_(rng_);
    bias_y_ = params_.bias_sigma_m * standard_normal_(rng_);
  }

  // The recorded sample of the next clean sample (times increasing), nullopt when the detector drops it.
  std::optional<data::TrackSample> next(const data::TrackSample& clean) {
    if (last_t_s_) {
      const double dt = clean.t_s - *last_t_s_;
      const double keep = std::exp(-dt / params_.bias_time_constant_s);
      const double innovation = params_.bias_sigma_m * std::sqrt(1.0 - keep * keep);
      bias_x_ = keep * bias_x_ + innovation * standard_normal_(rng_);
      bias_y_ = keep * bias_y_ + innovation * standard_normal_(rng_);
    }
    last_t_s_ = clean.t_s;
    const double noise_x = params_.position_sigma_m * standard_normal_(rng_);
    const double noise_y = params_.position_sigma_m * standard_normal_(rng_);
    if (dropped_(rng_)) return std::nullopt;  // drawn for every sample, so the stream does not shift with the rate
    return data::TrackSample{clean.t_s, clean.x_m + bias_x_ + noise_x, clean.y_m + bias_y_ + noise_y};
  }

 private:
  NoiseParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> standard_normal_{0.0, 1.0};
  std::bernoulli_distribution dropped_;
  double bias_x_ = 0;
  double bias_y_ = 0;
  std::optional<double> last_t_s_;
};

}  // namespace actseq::sim::detail
