// Noise model: exact Ornstein-Uhlenbeck bias discretisation plus white noise and Bernoulli drops.
#include "actseq/sim/noise.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>

#include "actseq/core/error.hpp"
#include "random_streams.hpp"

namespace actseq::sim {

void NoiseParams::validate() const {
  const auto non_negative = [](double v, const char* name) {
    if (!(v >= 0 && std::isfinite(v))) throw ConfigError(fmt::format("noise {} must be >= 0, got {}", name, v));
  };
  non_negative(position_sigma_m, "position sigma");
  non_negative(bias_sigma_m, "bias sigma");
  if (!(bias_time_constant_s > 0 && std::isfinite(bias_time_constant_s)))
    throw ConfigError(fmt::format("noise bias time constant must be > 0 s, got {}", bias_time_constant_s));
  if (!(drop_probability >= 0 && drop_probability < 1))
    throw ConfigError(fmt::format("noise drop probability must be in [0, 1), got {}", drop_probability));
  driver.validate();
}

data::Scene apply_noise(const data::Scene& truth, const NoiseParams& params, std::uint64_t seed, NoiseReport* report) {
  params.validate();
  NoiseReport counts;
  data::Scene noisy;
  noisy.source = truth.source;
  noisy.city = truth.city;
  noisy.tracks.reserve(truth.tracks.size());

  std::normal_distribution<double> standard_normal(0.0, 1.0);
  std::bernoulli_distribution dropped(params.drop_probability);
  for (const data::Track& track : truth.tracks) {
    std::mt19937_64 rng(detail::noise_stream_seed(seed, track.id));
    standard_normal.reset();
    data::Track out;
    out.id = track.id;
    out.type = track.type;
    out.samples.reserve(track.samples.size());

    // The bias starts from its stationary distribution, then follows the exact OU update over each time gap.
    double bias_x = params.bias_sigma_m * standard_normal(rng);
    double bias_y = params.bias_sigma_m * standard_normal(rng);
    for (std::size_t i = 0; i < track.samples.size(); ++i) {
      const data::TrackSample& s = track.samples[i];
      if (i > 0) {
        const double dt = s.t_s - track.samples[i - 1].t_s;
        const double keep = std::exp(-dt / params.bias_time_constant_s);
        const double innovation = params.bias_sigma_m * std::sqrt(1.0 - keep * keep);
        bias_x = keep * bias_x + innovation * standard_normal(rng);
        bias_y = keep * bias_y + innovation * standard_normal(rng);
      }
      const double noise_x = params.position_sigma_m * standard_normal(rng);
      const double noise_y = params.position_sigma_m * standard_normal(rng);
      ++counts.samples_in;
      if (dropped(rng)) {  // drawn for every sample, so the stream does not shift with the drop rate elsewhere
        ++counts.samples_dropped;
        continue;
      }
      out.samples.push_back({s.t_s, s.x_m + bias_x + noise_x, s.y_m + bias_y + noise_y});
    }
    if (out.samples.empty()) {
      ++counts.tracks_lost;
      continue;
    }
    noisy.tracks.push_back(std::move(out));
  }
  if (report) *report = counts;
  return noisy;
}

}  // namespace actseq::sim

namespace actseq::sim {

data::Scene make_recording(const data::Scene& clean, const std::vector<TrackLanes>& lanes, const map::LaneGraph& graph,
                           const NoiseParams& params, std::uint64_t seed, NoiseReport* report) {
  params.validate();
  DriverBehaviourReport driven_report;
  const data::Scene driven = apply_driver_behaviour(clean, lanes, graph, params.driver, seed, &driven_report);
  data::Scene recording = apply_noise(driven, params, seed, report);
  if (report) report->driver = driven_report;
  return recording;
}

}  // namespace actseq::sim
