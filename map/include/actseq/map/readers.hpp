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
  // Argoverse 2 has no turn attribute: an intersection lane whose heading changes by more than this
  // (degrees, signed: + left) is a turn; above `av2_uturn_threshold_deg` it is a u-turn.
  double av2_turn_threshold_deg = 30.0;
  double av2_uturn_threshold_deg = 150.0;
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
std::vector<std::string> write_argoverse1_xml(const LaneGraph& graph, const std::filesystem::path& path);
std::string format_argoverse1_xml(const LaneGraph& graph, std::vector<std::string>* written_ids = nullptr);

}  // namespace actseq::map
