#include "actseq/map/map_summary.hpp"

namespace actseq::map {

MapSummary summarize_map(const LoadedMap& loaded) {
  MapSummary summary;
  summary.format = loaded.format;
  summary.city = loaded.city;
  summary.lanes = loaded.graph.size();
  summary.bounds = loaded.graph.bounds();
  for (const Lane& lane : loaded.graph.lanes()) {
    summary.intersection_lanes += lane.in_intersection;
    summary.traffic_control_lanes += lane.has_traffic_control;
    summary.turn_left += lane.turn == TurnDirection::left;
    summary.turn_right += lane.turn == TurnDirection::right;
    summary.turn_uturn += lane.turn == TurnDirection::uturn;
    summary.successor_links += lane.successors.size();
    summary.neighbour_links += lane.left_neighbour.has_value() + lane.right_neighbour.has_value();
    summary.total_length_m += lane.length_m();
  }
  summary.problems = loaded.graph.validate();
  return summary;
}

}  // namespace actseq::map
