// Road layouts drawn from a layout family and a seed: SUMO plain XML (nodes, edges with shapes, lane-to-lane
// connections, junction types) for netconvert, and flows over every entry-exit pair the layout connects.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "actseq/sim/layout_recipe.hpp"

namespace actseq::sim {

// A flow the layout asks for: from an entry road to an exit road it reaches (never back up the entry road).
struct LayoutFlow {
  std::string from;
  std::string to;
  double vehicles_per_hour = 0;
};

struct GeneratedLayout {
  std::string nodes_xml;        // <nodes>: junctions (priority / traffic_light), road ends, lane-count changes
  std::string edges_xml;        // <edges>: one edge per road and direction, curved roads with a shape
  std::string connections_xml;  // <connections>: every lane-to-lane connection (netconvert guesses none)
  std::vector<LayoutFlow> flows;
  // What was drawn (family, seed, junctions with legs and control, approaches with lanes and turn-lane layout,
  // bays, lane drops, ramps, curved roads, the shares): one JSON object, written into the run's manifest.
  std::string description_json;
};

// Deterministic: the same recipe and seed give the same bytes; another seed gives another geometry.
GeneratedLayout generate_layout(const LayoutRecipe& recipe, std::uint64_t seed);

}  // namespace actseq::sim
