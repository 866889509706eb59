// Noise model: exact Ornstein-Uhlenbeck bias discretisation plus white noise and Bernoulli drops.
#include "actseq/sim/noise.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>
#include <string_view>

#include "actseq/core/error.hpp"

namespace actseq::sim {

namespace {

// splitmix64 (Steele, Lea, Flood 2014): mixes seed and id hash into an independent stream seed.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return h;
}

}  // namespace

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
    std::mt19937_64 rng(mix(seed ^ mix(fnv1a(track.id))));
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
