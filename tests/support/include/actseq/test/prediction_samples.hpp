// Samples whose k-NN features and labels are known by construction, and tiny datasets of them, for the tests of
// the baselines, the prediction metrics, `actseq eval` and `actseq baseline`.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/data/sample.hpp"

namespace actseq::test {

// 30 future labels: cruise, with `action` on steps [from, from + length).
inline std::vector<data::Action> future_with(data::Action action, std::size_t from, std::size_t length) {
  std::vector<data::Action> labels(30, data::Action::cruise);
  for (std::size_t k = from; k < from + length && k < labels.size(); ++k) labels[k] = action;
  return labels;
}

// A target driving straight at `step_m` metres per 0.1 s step along `heading_rad` (from +x, counter-clockwise),
// alone, at t0 = 10 + number s; its k-NN feature is (-19 step_m, 0, -18 step_m, 0, ..., 0, 0) at any heading.
inline data::Sample straight_target(const std::string& scene, int number, double step_m, double heading_rad,
                                    std::vector<data::Action> labels) {
  data::Sample s;
  s.scene = scene;
  s.target_id = "car-" + std::to_string(number);
  s.t0_s = 10.0 + number;
  s.map_key = "stand-in.xml";
  s.origin_x_m = 500.0 + 40.0 * number;
  s.origin_y_m = -300.0;
  const double ux = std::cos(heading_rad), uy = std::sin(heading_rad);
  data::AgentHistory target{s.target_id, data::ObjectType::agent, {}};
  for (int k = 0; k < 20; ++k) {
    const double back_m = (19 - k) * step_m;
    target.observed.push_back(data::AgentState{static_cast<float>(-back_m * ux), static_cast<float>(-back_m * uy),
                                               static_cast<float>(10 * step_m * ux),
                                               static_cast<float>(10 * step_m * uy)});
  }
  s.agents = {target};
  s.future_labels = std::move(labels);
  for (int k = 1; k <= 30; ++k)
    s.future_positions.push_back({static_cast<float>(k * step_m * ux), static_cast<float>(k * step_m * uy)});
  return s;
}

// A target at (x, y) in the map frame at t0 (the sample's origin), with constant velocity (vx, vy) over its 2 s of
// history: for the map heuristic, which looks at where on the lane graph it is and where it is heading.
inline data::Sample moving_target(int number, double x, double y, double vx, double vy,
                                  std::vector<data::Action> labels) {
  data::Sample s = straight_target("scene", number, 1.0, 0.0, std::move(labels));
  s.origin_x_m = x;
  s.origin_y_m = y;
  for (std::size_t k = 0; k < 20; ++k) {
    const double back_s = 0.1 * static_cast<double>(19 - k);
    s.agents[0].observed[k] = data::AgentState{static_cast<float>(-vx * back_s), static_cast<float>(-vy * back_s),
                                               static_cast<float>(vx), static_cast<float>(vy)};
  }
  return s;
}

// A dataset with one unit per split, in the order given; maps/stand-in.xml holds `map` (by default no map at all,
// which only the baselines that ignore maps can work with).
struct SplitSamples {
  std::string split;
  std::vector<data::Sample> samples;
};
inline data::Manifest write_prediction_dataset(const std::filesystem::path& root,
                                               const std::vector<SplitSamples>& splits,
                                               const std::string& map = "<map>no lanes</map>\n") {
  data::DatasetBuildOptions options;
  options.unit_count = static_cast<std::uint32_t>(splits.size());
  options.parameters = {{"source", "prediction test samples"}};
  data::DatasetWriter writer(root, options);
  std::set<std::string> keys;  // every map key a sample names gets the same map
  for (const SplitSamples& split : splits)
    for (const data::Sample& sample : split.samples) keys.insert(sample.map_key);
  for (const std::string& key : keys) writer.add_map(key, map);
  for (std::size_t u = 0; u < splits.size(); ++u)
    writer.write_unit(data::BuildUnit{static_cast<std::uint32_t>(u)}, splits[u].split, splits[u].samples);
  return writer.finalize();
}

}  // namespace actseq::test
