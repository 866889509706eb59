// Samples and small dataset folders built in code for the rasterizer and batch loader tests.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/data/sample.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/test/map_builders.hpp"

namespace actseq::test {

// A target at the origin at t0 driving at (vx, vy) m/s (constant velocity, so its past steps lie behind it), with
// no other agents. Map key "corridor.xml", origin (origin_x, origin_y) in the map frame.
inline data::Sample target_only_sample(const std::string& scene, float vx, float vy, double origin_x = 100.0,
                                       double origin_y = 0.0) {
  data::Sample s;
  s.scene = scene;
  s.target_id = "target";
  s.t0_s = 10.0;
  s.map_key = "corridor.xml";
  s.origin_x_m = origin_x;
  s.origin_y_m = origin_y;
  data::AgentHistory target{"target", data::ObjectType::agent, {}};
  for (int k = 0; k < 20; ++k) {
    const float back = 0.1F * static_cast<float>(19 - k);  // seconds before t0
    target.observed.push_back(data::AgentState{-vx * back, -vy * back, vx, vy});
  }
  s.agents = {target};
  s.target = 0;
  s.future_labels.assign(30, data::Action::cruise);
  for (int k = 1; k <= 30; ++k)
    s.future_positions.push_back({vx * 0.1F * static_cast<float>(k), vy * 0.1F * static_cast<float>(k)});
  return s;
}

// An agent standing still at (x, y) relative to the origin with velocity (vx, vy), present at every observed step
// from `first_step` on.
inline data::AgentHistory other_agent(const std::string& id, float x, float y, float vx, float vy,
                                      std::size_t first_step = 0) {
  data::AgentHistory agent{id, data::ObjectType::others, {}};
  for (std::size_t k = 0; k < 20; ++k)
    agent.observed.push_back(k >= first_step ? std::optional(data::AgentState{x, y, vx, vy}) : std::nullopt);
  return agent;
}

// One split "train" of `samples` in one unit, with the three-lane corridor stored as "corridor.xml".
inline void write_corridor_dataset(const std::filesystem::path& root, const std::vector<data::Sample>& samples) {
  data::DatasetBuildOptions options;
  options.unit_count = 1;
  data::DatasetWriter writer(root, options);
  writer.add_map("corridor.xml", map::format_argoverse1_xml(three_lane_corridor()));
  writer.write_unit(data::BuildUnit(0), "train", samples);
  writer.finalize();
}

}  // namespace actseq::test
