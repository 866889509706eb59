// Noise model: exact Ornstein-Uhlenbeck bias discretisation plus white noise and Bernoulli drops (track_noise.hpp).
#include "actseq/sim/noise.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>

#include "actseq/core/error.hpp"
#include "track_noise.hpp"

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

  for (const data::Track& track : truth.tracks) {
    detail::TrackNoise noise(params, seed, track.id);
    data::Track out;
    out.id = track.id;
    out.type = track.type;
    out.samples.reserve(track.samples.size());
    for (const data::TrackSample& s : track.samples) {
      ++counts.samples_in;
      if (std::optional<data::TrackSample> recorded = noise.next(s)) {
        out.samples.push_back(*recorded);
      } else {
        ++counts.samples_dropped;
      }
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
