// Scenes whose paper-spec rasters are pinned by a hash (test_raster_options.cpp): the rasters of configs/paper.json
// and configs/cpu.json must stay byte-identical when the rasterizer gains options.
#pragma once

#include <cstdint>
#include <cstring>
#include <numbers>
#include <span>
#include <vector>

#include "actseq/predictor/raster.hpp"
#include "raster_test_data.hpp"

namespace actseq::test {

struct GoldenScene {
  data::Sample sample;
  const map::LaneGraph* lanes = nullptr;
  double rotation_rad = 0;
};

// FNV-1a over the bytes of the floats: a change of any bit of any layer changes it.
inline std::uint64_t fnv1a(std::span<const float> values) {
  std::uint64_t hash = 14695981039346656037ULL;
  for (const float value : values) {
    unsigned char bytes[sizeof(float)];
    std::memcpy(bytes, &value, sizeof(float));
    for (const unsigned char b : bytes) hash = (hash ^ b) * 1099511628211ULL;
  }
  return hash;
}

// A car on the corridor's middle lane with neighbours, turned by the augmentation; a car approaching the 4-way
// junction from the west, turned the other way; a car standing in the junction (heading from the nearest lane).
inline std::vector<GoldenScene> golden_scenes(const map::LaneGraph& corridor, const map::LaneGraph& junction) {
  std::vector<GoldenScene> scenes;
  data::Sample middle = target_only_sample("middle", 9.0F, 0.4F, 80.0, 3.3);
  middle.agents.push_back(other_agent("ahead", 12.0F, 0.3F, 8.0F, 0.0F));
  middle.agents.push_back(other_agent("left", -4.0F, 3.4F, 10.0F, 0.5F, 6));
  middle.agents.push_back(other_agent("behind_right", -15.0F, -3.6F, 11.0F, -0.2F));
  scenes.push_back({middle, &corridor, 0.07});
  data::Sample approach = target_only_sample("approach", 7.0F, 0.0F, -22.0, -1.6);
  approach.map_key = "junction";
  approach.agents.push_back(other_agent("oncoming", 30.0F, 3.5F, -7.0F, 0.0F));
  approach.agents.push_back(other_agent("crossing", 21.0F, -14.0F, 0.0F, 6.0F));
  scenes.push_back({approach, &junction, -0.05});
  data::Sample standing = target_only_sample("standing", 0.0F, 0.0F, 1.7, -4.0);
  standing.map_key = "junction";
  standing.agents.push_back(other_agent("queue", 0.0F, -7.0F, 0.0F, 0.0F));
  scenes.push_back({standing, &junction, 0.0});
  return scenes;
}

// The hash of every golden scene's raster under `spec`, rendered into one buffer after another.
inline std::uint64_t golden_hash(const predictor::RasterSpec& spec) {
  const map::LaneGraph corridor = three_lane_corridor();
  const map::LaneGraph junction = four_way_intersection();
  const predictor::Rasterizer rasterizer(spec);
  std::vector<float> all;
  std::vector<float> out(spec.floats_per_sample());
  for (const GoldenScene& scene : golden_scenes(corridor, junction)) {
    rasterizer.render(scene.sample, scene.lanes, scene.rotation_rad, out);
    all.insert(all.end(), out.begin(), out.end());
  }
  return fnv1a(all);
}

}  // namespace actseq::test
