// Map readers and writers: SUMO .net.xml, Argoverse 1 vector-map XML, Argoverse 2 log-map JSON -> LaneGraph.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/map/lane_graph.hpp"

namespace actseq::map {

enum class MapFormat { sumo_net, argoverse1, argoverse2 };
std::string_view to_string(MapFormat format);

struct MapReadOptions {
  // Argoverse 2 has no turn attribute: an intersection lane whose total heading change along its resampled
  // centerline (geometry::total_heading_change, degrees, + = left) exceeds +-av2_turn_threshold_deg is a left /
  // right turn; beyond +-av2_uturn_threshold_deg it is a u-turn. Lanes outside intersections are never turns.
  // The change is measured between chords, so an arc of A degrees reads about A * (n - 2) / (n - 1) for
  // n = av2_centerline_points (a 90 degree corner reads 80 with the default 10 points).
  double av2_turn_threshold_deg = 30.0;
  double av2_uturn_threshold_deg = 150.0;
  // AV2 sometimes draws part of a turn's curvature outside the junction lane (a slightly curved junction lane and a
  // strongly curved connector after it, issue 9): a junction lane that curves by at least av2_chain_min_own_deg but
  // stays below the threshold is judged over its chain, itself plus the lane directly before and after it where that
  // lane is its only link that way (and links only to it), has no neighbours (a road with neighbours that bends is a
  // road), is at most av2_chain_max_connector_length_m long and curves the same way. Past +-av2_turn_threshold_deg
  // over the chain (joints included) it is a left / right turn, never a u-turn. 0 m = no chains (before issue 9).
  double av2_chain_max_connector_length_m = 30.0;
  double av2_chain_min_own_deg = 5.0;
  // Argoverse 2 centerline: boundaries are resampled to this many points (equal arc length) and averaged.
  std::size_t av2_centerline_points = 10;
  // Argoverse 1 has no widths; SUMO lanes without a width attribute use SUMO's default 3.2 m.
  double default_width_m = 3.5;
  BuildOptions build{};

  void validate() const;  // throws ConfigError
};

struct LoadedMap {
  MapFormat format;
  std::string city;  // Argoverse city name where the file says it ("PIT", "MIA"), else empty
  LaneGraph graph;
};

// Detects the format from the file content (root element / JSON keys); throws InputError if unknown.
MapFormat detect_map_format(const std::filesystem::path& path);
// City code in an Argoverse file name ("PIT" from pruned_argoverse_PIT_10314_vector_map.xml or from
// log_map_archive_<log>____PIT_city_31785.json); empty when the name follows neither pattern.
std::string argoverse_city_from_filename(const std::filesystem::path& path);

// What the readers keep and how they fail (every error names the file, and the line or lane id):
// - SUMO: normal and internal (":...") lanes open to passenger cars; crossings, walking areas, connectors and
//   lanes cars may not use are dropped, and connections touching them skipped. Successors follow <connection>
//   (through via= internal lanes); an internal lane's turn is the dir of the connection through it (or, for
//   the second piece of a split internal lane, of the connection leaving it): l/L left, r/R right, t u-turn.
//   Internal lanes with no extent are bypassed. Neighbours: next kept lane index on the same normal edge.
//   Lanes without a width use SUMO's 3.2 m. Unknown lanes or edges in a connection are errors.
// - Argoverse 1: unknown node refs, duplicate ids, bad numbers are errors with the line; unknown lane ids
//   follow options.build.unknown_references (default: error, with the line). Widths are default_width_m.
// - Argoverse 2: VEHICLE and BUS lanes only (references to dropped lanes are skipped); ids outside the crop
//   are build warnings, never errors (whatever options.build says); a neighbour running the opposite way
//   (AV2 links lanes across the centre line) is not kept, since LaneGraph neighbours share a direction.

LaneGraph read_sumo_net(const std::filesystem::path& path, const MapReadOptions& options = {});
LaneGraph read_argoverse1_xml(const std::filesystem::path& path, const MapReadOptions& options = {});
LaneGraph read_argoverse2_json(const std::filesystem::path& path, const MapReadOptions& options = {});
// Same, from text in memory (`source` names it in errors): used by the fuzzers and tests.
LaneGraph parse_sumo_net(std::string_view text, const std::string& source, const MapReadOptions& options = {});
LaneGraph parse_argoverse1_xml(std::string_view text, const std::string& source, const MapReadOptions& options = {});
LaneGraph parse_argoverse2_json(std::string_view text, const std::string& source, const MapReadOptions& options = {});

// Any of the three, detected.
LoadedMap read_map(const std::filesystem::path& path, const MapReadOptions& options = {});

// Argoverse 1 vector-map XML (`pruned_argoverse_<CITY>_<ID>_vector_map.xml` layout). External ids that are not
// integers are renumbered (Argoverse ids are integers); the mapping is returned, in lane-index order.
// Nodes are numbered from 1. AV1 knows only LEFT / RIGHT / NONE, so a u-turn lane is written as NONE; widths
// are not written. The file is written atomically.
std::vector<std::string> write_argoverse1_xml(const LaneGraph& graph, const std::filesystem::path& path);
std::string format_argoverse1_xml(const LaneGraph& graph, std::vector<std::string>* written_ids = nullptr);

}  // namespace actseq::map
