// What a map file holds (`actseq map info`): its format and city, lane counts by kind and turn, links, total lane
// length, bounds, and the problems the lane graph's validation finds.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "actseq/map/geometry.hpp"
#include "actseq/map/readers.hpp"

namespace actseq::map {

struct MapSummary {
  MapFormat format = MapFormat::argoverse1;
  std::string city;
  std::size_t lanes = 0;
  std::size_t intersection_lanes = 0;
  std::size_t traffic_control_lanes = 0;
  std::size_t turn_left = 0;
  std::size_t turn_right = 0;
  std::size_t turn_uturn = 0;
  std::size_t successor_links = 0;
  std::size_t neighbour_links = 0;
  double total_length_m = 0;
  geometry::BoundingBox bounds;
  std::vector<std::string> problems;
};

MapSummary summarize_map(const LoadedMap& loaded);

}  // namespace actseq::map
