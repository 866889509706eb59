// A synthetic Argoverse 2 style log map of a grid city: many short lane segments, for load and query benchmarks.
#pragma once

#include <cstddef>
#include <string>

namespace actseq::bench {

struct SyntheticCityParams {
  int blocks = 30;         // intersections per side
  double block_m = 100.0;  // spacing of intersections
  int lanes_per_direction = 2;
  int segments_per_street = 3;  // lane segments along one street between intersections, per lane
  double rotation_deg = 17.0;   // off the axes, like real maps
};

// JSON text in the AV2 log-map layout; `lane_segments` counts what was written.
std::string synthetic_av2_city(const SyntheticCityParams& params, std::size_t* lane_segments = nullptr);

}  // namespace actseq::bench
