// The parts of the driver-behaviour model that the whole-track recording (driver_behaviour.cpp) and the online one
// (online_recording.cpp) share: per-track draws of wander and corner cutting, and the corner-cut pull.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "actseq/map/lane_graph.hpp"
#include "actseq/sim/driver_behaviour.hpp"
#include "random_streams.hpp"

namespace actseq::sim::detail {

constexpr std::size_t wander_components = 3;
// Stream purposes: each part of the model draws from its own stream, so changing one leaves the others alone.
constexpr std::uint64_t wander_stream = 1;
constexpr std::uint64_t corner_stream = 2;
constexpr std::uint64_t cut_stream = 3;
// Timestamps are multiples of the step; comparisons allow for their rounding.
constexpr double time_tolerance_s = 1e-9;

// One track's wander: a sum of sinusoids of equal amplitude over the distance driven, a smooth lateral offset with
// no drift that stands still when the car does.
struct Wander {
  double component_amplitude_m = 0;
  std::array<double, wander_components> wavenumber_rad_m{};
  std::array<double, wander_components> phase_rad{};

  double at(double odometer_m) const {
    double sum = 0;
    for (std::size_t k = 0; k < wander_components; ++k)
      sum += std::sin(wavenumber_rad_m[k] * odometer_m + phase_rad[k]);
    return component_amplitude_m * sum;
  }
};

inline Wander draw_wander(const DriverBehaviourParams& p, std::uint64_t seed, const std::string& id) {
  std::mt19937_64 rng(detail::driver_stream_seed(seed, id, wander_stream));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Wander w;
  const double amplitude_m =
      p.wander_amplitude_min_m + unit(rng) * (p.wander_amplitude_max_m - p.wander_amplitude_min_m);
  // A / sqrt(K) per component: the sum has the rms of one sinusoid of amplitude A.
  w.component_amplitude_m = amplitude_m / std::sqrt(static_cast<double>(wander_components));
  for (std::size_t k = 0; k < wander_components; ++k) {
    const double wavelength_m =
        p.wander_wavelength_min_m + unit(rng) * (p.wander_wavelength_max_m - p.wander_wavelength_min_m);
    w.wavenumber_rad_m[k] = 2 * std::numbers::pi / wavelength_m;
    w.phase_rad[k] = 2 * std::numbers::pi * unit(rng);
  }
  return w;
}

inline double draw_corner_cut_fraction(const DriverBehaviourParams& p, std::uint64_t seed, const std::string& id) {
  std::mt19937_64 rng(detail::driver_stream_seed(seed, id, corner_stream));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  return p.corner_cut_fraction_min + unit(rng) * (p.corner_cut_fraction_max - p.corner_cut_fraction_min);
}

// Sagittas of the turning junction lanes, computed when first needed (a big map has many lanes no track uses).
class CornerCuts {
 public:
  explicit CornerCuts(const map::LaneGraph& graph) : graph_(graph), sagitta_m_(graph.size(), -1.0) {}

  // Signed pull towards the inside of the turn (+ = left) at arc length s on `lane`, for a track with fraction f.
  double pull_m(map::LaneIndex index, double s_m, double fraction, double max_m) {
    const map::Lane& lane = graph_.lane(index);
    if (!lane.in_intersection) return 0.0;
    double side = 0;
    if (lane.turn == map::TurnDirection::left) side = 1;
    if (lane.turn == map::TurnDirection::right) side = -1;
    if (side == 0) return 0.0;  // straight or u-turn (a u-turn makes the vehicle unlabelable anyway)
    double& sagitta = sagitta_m_[index.value()];
    if (sagitta < 0) sagitta = sagitta_m(lane);
    const double along = std::clamp(s_m / lane.length_m(), 0.0, 1.0);
    return side * std::min(fraction * sagitta, max_m) * std::sin(std::numbers::pi * along);
  }

 private:
  const map::LaneGraph& graph_;
  std::vector<double> sagitta_m_;  // -1 = not computed yet
};

}  // namespace actseq::sim::detail
