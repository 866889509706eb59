// actseq.Map's C++ side: a loaded lane graph shared by the functions that take a map (read_map, label), and the
// numpy arrays of its lanes, made at their first access.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "actseq/map/readers.hpp"
#include "bindings.hpp"

namespace actseq::python {

// Lane-indexed arrays (read-only); lists of lanes as compressed rows (offsets [lanes + 1] into entries).
struct LaneArrays {
  py::list ids;
  py::array turn, in_intersection, has_traffic_control, width_m, length_m;
  py::array successor_offsets, successors, predecessor_offsets, predecessors;
  py::array left_neighbour, right_neighbour;
  py::array centerline_offsets, centerline_points;
};

struct MapHandle {
  std::string source;  // the path it was read from
  std::shared_ptr<const map::LoadedMap> loaded;
  mutable std::optional<LaneArrays> arrays;
};

// read_map's work (without the GIL while the file is parsed).
std::shared_ptr<MapHandle> open_map(const std::filesystem::path& path);

}  // namespace actseq::python
