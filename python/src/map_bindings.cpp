// actseq.read_map and actseq.Map: a lane graph read by the map readers, its summary (`actseq map info --json`'s
// keys) and its lanes as numpy arrays (views of the immutable graph where its layout allows: centerlines).
#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "actseq/map/map_summary.hpp"
#include "actseq/map/readers.hpp"
#include "bindings.hpp"
#include "map_handle.hpp"

namespace actseq::python {

namespace {

// Compressed rows (CSR): offsets[i] .. offsets[i + 1] index the entries of lane i.
void lane_lists(const map::LaneGraph& graph, bool successors, py::array& offsets_out, py::array& entries_out) {
  std::vector<std::int64_t> offsets{0};
  std::vector<std::int32_t> entries;
  for (const map::Lane& lane : graph.lanes()) {
    for (const map::LaneIndex next : successors ? lane.successors : lane.predecessors)
      entries.push_back(static_cast<std::int32_t>(next.value()));
    offsets.push_back(static_cast<std::int64_t>(entries.size()));
  }
  offsets_out = read_only(owning_array(std::move(offsets)));
  entries_out = read_only(owning_array(std::move(entries)));
}

LaneArrays lane_arrays(const map::LaneGraph& graph) {
  LaneArrays out;
  std::vector<std::uint8_t> turn;
  std::vector<bool> junction, control;
  std::vector<double> width, length;
  std::vector<std::int32_t> left, right;
  std::vector<std::int64_t> point_offsets{0};
  std::vector<double> points;
  for (const map::Lane& lane : graph.lanes()) {
    out.ids.append(lane.external_id);
    turn.push_back(static_cast<std::uint8_t>(lane.turn));
    junction.push_back(lane.in_intersection);
    control.push_back(lane.has_traffic_control);
    width.push_back(lane.width_m);
    length.push_back(lane.length_m());
    left.push_back(lane.left_neighbour ? static_cast<std::int32_t>(lane.left_neighbour->value()) : -1);
    right.push_back(lane.right_neighbour ? static_cast<std::int32_t>(lane.right_neighbour->value()) : -1);
    for (const auto& p : lane.centerline) {
      points.push_back(p.x());
      points.push_back(p.y());
    }
    point_offsets.push_back(static_cast<std::int64_t>(points.size() / 2));
  }
  const auto bools = [](const std::vector<bool>& values) {
    py::array_t<bool> array(static_cast<py::ssize_t>(values.size()));
    auto view = array.mutable_unchecked<1>();
    for (std::size_t i = 0; i < values.size(); ++i) view(static_cast<py::ssize_t>(i)) = values[i];
    return read_only(array);
  };
  out.turn = read_only(owning_array(std::move(turn)));
  out.in_intersection = bools(junction);
  out.has_traffic_control = bools(control);
  out.width_m = read_only(owning_array(std::move(width)));
  out.length_m = read_only(owning_array(std::move(length)));
  out.left_neighbour = read_only(owning_array(std::move(left)));
  out.right_neighbour = read_only(owning_array(std::move(right)));
  const auto point_count = static_cast<py::ssize_t>(points.size() / 2);
  out.centerline_offsets = read_only(owning_array(std::move(point_offsets)));
  out.centerline_points = read_only(owning_array(std::move(points), {point_count, 2}));
  lane_lists(graph, true, out.successor_offsets, out.successors);
  lane_lists(graph, false, out.predecessor_offsets, out.predecessors);
  return out;
}

py::dict summary_dict(const MapHandle& handle) {
  const map::MapSummary s = map::summarize_map(*handle.loaded);
  py::list bbox;
  if (!s.bounds.empty())
    bbox = py::cast(std::vector<double>{s.bounds.min.x(), s.bounds.min.y(), s.bounds.max.x(), s.bounds.max.y()});
  py::dict out;
  out["map"] = handle.source;
  out["format"] = std::string(map::to_string(s.format));
  out["city"] = s.city;
  out["lanes"] = s.lanes;
  out["intersection_lanes"] = s.intersection_lanes;
  out["traffic_control_lanes"] = s.traffic_control_lanes;
  out["turn_left"] = s.turn_left;
  out["turn_right"] = s.turn_right;
  out["turn_uturn"] = s.turn_uturn;
  out["successor_links"] = s.successor_links;
  out["neighbour_links"] = s.neighbour_links;
  out["total_length_m"] = s.total_length_m;
  out["bbox"] = bbox;
  out["problem_count"] = s.problems.size();
  out["problems"] = s.problems;
  return out;
}

}  // namespace

std::shared_ptr<MapHandle> open_map(const std::filesystem::path& path) {
  auto handle = std::make_shared<MapHandle>();
  handle->source = path.string();
  {
    const py::gil_scoped_release unlocked;
    handle->loaded = std::make_shared<const map::LoadedMap>(map::read_map(path));
  }
  return handle;
}

void register_map(py::module_& module) {
  module.attr("TURNS") = py::make_tuple("none", "left", "right", "uturn");
  py::class_<MapHandle, std::shared_ptr<MapHandle>>(
      module, "Map",
      "A lane graph (SUMO .net.xml, Argoverse 1 XML or Argoverse 2 JSON), read once and immutable.\n"
      "\n"
      "Lanes are numbered 0 .. len(map) - 1 (lane indices); `ids` holds their external ids. Per-lane arrays are\n"
      "read-only numpy arrays; lists of lanes are compressed rows: the successors of lane i are\n"
      "successors[successor_offsets[i]:successor_offsets[i + 1]]. A neighbour index is -1 where there is none.")
      .def_property_readonly(
          "format", [](const MapHandle& m) { return std::string(map::to_string(m.loaded->format)); },
          "'sumo_net', 'argoverse1' or 'argoverse2'")
      .def_property_readonly(
          "city", [](const MapHandle& m) { return m.loaded->city; },
          "Argoverse city code where the file says it ('PIT'), else ''")
      .def_property_readonly("summary", &summary_dict,
                             "What `actseq map info --json` prints: format, lane counts by kind and turn, links, "
                             "total length, bbox [min x, min y, max x, max y], validation problems")
      .def("__len__", [](const MapHandle& m) { return m.loaded->graph.size(); })
      .def(
          "find",
          [](const MapHandle& m, const std::string& id) -> py::object {
            const auto found = m.loaded->graph.find(id);
            return found ? py::object(py::int_(found->value())) : py::object(py::none());
          },
          py::arg("lane_id"), "Lane index of an external id, or None")
      .def(
          "centerline",
          [](const py::object& self, std::size_t lane) {
            const auto& m = self.cast<const MapHandle&>();
            if (lane >= m.loaded->graph.size())
              throw py::index_error(fmt::format("lane {} of {}", lane, m.loaded->graph.size()));
            const auto& line = m.loaded->graph.lanes()[lane].centerline;
            // A view of the lane's points (Eigen 2-vectors are two packed doubles), kept alive by the map.
            return read_only(py::array_t<double>(
                {static_cast<py::ssize_t>(line.size()), py::ssize_t{2}},
                {static_cast<py::ssize_t>(sizeof(line[0])), static_cast<py::ssize_t>(sizeof(double))},
                line.front().data(), self));
          },
          py::arg("lane"), "Centerline of one lane, float64 [points, 2] (x, y in metres), a view into the map")
      .def("__repr__", [](const MapHandle& m) {
        return fmt::format("<actseq.Map {} {} lanes from {}>", map::to_string(m.loaded->format), m.loaded->graph.size(),
                           m.source);
      });

  // The lane arrays: computed at the first access and kept on the handle (the graph never changes).
  const auto arrays = [](const MapHandle& m) -> const LaneArrays& {
    if (!m.arrays) m.arrays = lane_arrays(m.loaded->graph);
    return *m.arrays;
  };
  auto map_class = py::reinterpret_borrow<py::class_<MapHandle, std::shared_ptr<MapHandle>>>(module.attr("Map"));
  map_class.def_property_readonly(
      "ids", [arrays](const MapHandle& m) { return arrays(m).ids; }, "External lane ids (list of str), by index");
  const auto array_property = [&](const char* name, py::array LaneArrays::*field, const char* doc) {
    map_class.def_property_readonly(
        name, [arrays, field](const MapHandle& m) { return arrays(m).*field; }, doc);
  };
  array_property("turn", &LaneArrays::turn, "uint8 [lanes]: index into TURNS (0 none, 1 left, 2 right, 3 uturn)");
  array_property("in_intersection", &LaneArrays::in_intersection, "bool [lanes]");
  array_property("has_traffic_control", &LaneArrays::has_traffic_control, "bool [lanes]");
  array_property("width_m", &LaneArrays::width_m, "float64 [lanes]");
  array_property("length_m", &LaneArrays::length_m, "float64 [lanes]: centerline length");
  array_property("successor_offsets", &LaneArrays::successor_offsets, "int64 [lanes + 1] into successors");
  array_property("successors", &LaneArrays::successors, "int32 lane indices, lane by lane");
  array_property("predecessor_offsets", &LaneArrays::predecessor_offsets, "int64 [lanes + 1] into predecessors");
  array_property("predecessors", &LaneArrays::predecessors, "int32 lane indices, lane by lane");
  array_property("left_neighbour", &LaneArrays::left_neighbour, "int32 [lanes]: same direction of travel; -1 none");
  array_property("right_neighbour", &LaneArrays::right_neighbour, "int32 [lanes]: same direction of travel; -1 none");
  array_property("centerline_offsets", &LaneArrays::centerline_offsets,
                 "int64 [lanes + 1] into centerline_points (lane i: rows offsets[i] .. offsets[i + 1])");
  array_property("centerline_points", &LaneArrays::centerline_points, "float64 [points, 2]: every centerline");

  module.def("read_map", &open_map, py::arg("path"),
             "Reads a lane graph: SUMO .net.xml, Argoverse 1 vector-map XML or Argoverse 2 log-map JSON (detected "
             "from the content), as `actseq map info` does. Raises InputError (3), MissingIdError (4), "
             "GeometryError (5) or IoError (6) naming the file.");
}

}  // namespace actseq::python
