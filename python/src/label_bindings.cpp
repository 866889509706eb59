// actseq.label: the labeler over a recording, from an Argoverse CSV or numpy arrays, with `actseq label`'s
// parameters (defaults, a config, key=value overrides) and its per-step results as numpy arrays.
#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/labeler/params.hpp"
#include "bindings.hpp"
#include "map_handle.hpp"

namespace actseq::python {

namespace {

bool is_path(py::handle value) { return py::isinstance<py::str>(value) || py::hasattr(value, "__fspath__"); }

labeler::LabelerParams labeler_params(const py::object& config, const std::vector<std::string>& overrides) {
  labeler::LabelerParams params;
  if (config.is_none()) {
  } else if (py::isinstance<py::dict>(config)) {
    params = labeler::labeler_params_from_json(to_json(config, "config"), "config");
  } else if (is_path(config)) {
    params = labeler::load_labeler_params(config.cast<std::filesystem::path>());
  } else {
    throw ConfigError("config: a dict of labeler parameters or the path of a JSON file (actseq label --print-config)");
  }
  for (const std::string& assignment : overrides) labeler::apply_param_override(params, assignment);
  params.validate();
  return params;
}

InputError row_error(py::ssize_t row, const std::string& what) {
  return InputError(fmt::format("tracks: row {}: {}", row, what));
}

// A scene from columns: one row per sample, tracks in the order their first row appears (as the CSV reader keeps
// them), with the CSV reader's checks on every row.
data::Scene scene_from_columns(const py::dict& columns) {
  for (const char* key : {"track_id", "t", "x", "y"})
    if (!columns.contains(key))
      throw ConfigError(
          fmt::format("tracks: the dict needs the columns track_id, t, x, y (and may have "
                      "object_type); '{}' is missing",
                      key));
  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const auto t = Doubles::ensure(columns["t"]);
  const auto x = Doubles::ensure(columns["x"]);
  const auto y = Doubles::ensure(columns["y"]);
  if (!t || !x || !y) throw ConfigError("tracks: t, x and y must be numeric arrays");
  const py::object as_array = py::module_::import("numpy").attr("asarray");
  const py::object id_array = as_array(columns["track_id"]);
  const py::list ids(id_array.attr("tolist")());
  const py::ssize_t rows = t.size();
  // Every column 1-d (unchecked<1> below would throw an internal error on a 2-d x) and of t's length.
  if (x.size() != rows || y.size() != rows || static_cast<py::ssize_t>(ids.size()) != rows || t.ndim() != 1 ||
      x.ndim() != 1 || y.ndim() != 1 || id_array.attr("ndim").cast<int>() != 1)
    throw ConfigError(
        fmt::format("tracks: track_id, t, x and y must be 1-d and of one length (t has {} values)", rows));
  py::list types;
  if (columns.contains("object_type")) {
    const py::object type_array = as_array(columns["object_type"]);
    types = py::list(type_array.attr("tolist")());
    if (static_cast<py::ssize_t>(types.size()) != rows || type_array.attr("ndim").cast<int>() != 1)
      throw ConfigError(fmt::format("tracks: object_type has {} values for {} rows", types.size(), rows));
  }
  data::Scene scene;
  scene.source = "tracks";
  std::unordered_map<std::string, std::size_t> track_of_id;
  const auto tv = t.unchecked<1>();
  const auto xv = x.unchecked<1>();
  const auto yv = y.unchecked<1>();
  for (py::ssize_t row = 0; row < rows; ++row) {
    const std::string id = py::str(ids[static_cast<std::size_t>(row)]).cast<std::string>();
    data::ObjectType type = data::ObjectType::others;
    if (types.size() > 0) {
      const std::string text = py::str(types[static_cast<std::size_t>(row)]).cast<std::string>();
      const auto parsed = data::parse_object_type(text);
      if (!parsed)
        throw row_error(row, fmt::format("object_type {} is not AGENT, AV or OTHERS", quote_for_message(text)));
      type = *parsed;
    }
    const double ts = tv(row), xs = xv(row), ys = yv(row);
    if (!std::isfinite(ts) || !std::isfinite(xs) || !std::isfinite(ys))
      throw row_error(row, fmt::format("track {}: a non-finite t, x or y", quote_for_message(id)));
    if (std::abs(xs) > data::max_abs_coordinate_m || std::abs(ys) > data::max_abs_coordinate_m ||
        std::abs(ts) > data::max_abs_timestamp_s)
      throw row_error(row, fmt::format("track {}: t, x or y out of range", quote_for_message(id)));
    const auto [it, added] = track_of_id.try_emplace(id, scene.tracks.size());
    if (added) {
      if (type == data::ObjectType::agent && scene.focal())
        throw row_error(row, fmt::format("a second AGENT track {}", quote_for_message(id)));
      scene.tracks.push_back({id, type, {}});
    }
    data::Track& track = scene.tracks[it->second];
    if (!added && types.size() > 0 && type != track.type)
      throw InputError("tracks", row,
                       fmt::format("track {} is {} here and {} before", quote_for_message(id), data::to_string(type),
                                   data::to_string(track.type)));
    if (!track.samples.empty() && ts <= track.samples.back().t_s)
      throw InputError("tracks", row,
                       fmt::format("track {}: t={} is not after the track's previous sample (t={})",
                                   quote_for_message(id), ts, track.samples.back().t_s));
    track.samples.push_back({ts, xs, ys});
  }
  return scene;
}

py::dict track_result(const map::LaneGraph& graph, const labeler::TrackLabels& labels) {
  const std::size_t n = labels.steps.size();
  std::vector<double> t(n), x(n), y(n), vx(n), vy(n), confidence(n);
  std::vector<std::int32_t> lane(n);
  std::vector<std::int8_t> action(n);
  py::list lane_ids;
  for (std::size_t i = 0; i < n; ++i) {
    const labeler::LabeledStep& step = labels.steps[i];
    t[i] = step.state.t_s;
    x[i] = step.state.position.x();
    y[i] = step.state.position.y();
    vx[i] = step.state.velocity.x();
    vy[i] = step.state.velocity.y();
    confidence[i] = step.confidence;
    lane[i] = step.lane ? static_cast<std::int32_t>(step.lane->value()) : -1;
    lane_ids.append(step.lane ? graph.lane(*step.lane).external_id : std::string());
    action[i] = step.action ? static_cast<std::int8_t>(*step.action) : std::int8_t{-1};
  }
  py::list ordered;
  for (const data::Action a : labels.ordered) ordered.append(std::string(data::to_code(a)));
  py::dict out;
  out["track_id"] = labels.track_id;
  out["object_type"] = std::string(data::to_string(labels.type));
  out["labelable"] = labels.labelable;
  out["reason"] = labels.reason ? py::object(py::str(std::string(labeler::to_string(*labels.reason)))) : py::none();
  out["reason_detail"] = labels.labelable ? py::object(py::none()) : py::object(py::str(labels.reason_detail));
  out["ordered"] = ordered;
  out["t"] = owning_array(std::move(t));
  out["x"] = owning_array(std::move(x));
  out["y"] = owning_array(std::move(y));
  out["vx"] = owning_array(std::move(vx));
  out["vy"] = owning_array(std::move(vy));
  out["lane"] = owning_array(std::move(lane));
  out["lane_id"] = lane_ids;
  out["action"] = owning_array(std::move(action));
  out["confidence"] = owning_array(std::move(confidence));
  if (labels.map_cut) {
    py::dict cut;
    cut["first_step"] = labels.map_cut->first_step;
    cut["end_step"] = labels.map_cut->end_step;
    cut["cut_at_start"] = labels.map_cut->cut_at_start;
    cut["cut_at_end"] = labels.map_cut->cut_at_end;
    cut["detail"] = labels.map_cut->detail;
    out["map_cut"] = cut;
  } else {
    out["map_cut"] = py::none();
  }
  return out;
}

py::list label(const py::object& map_arg, const py::object& tracks, const std::string& agents, const py::object& config,
               const std::vector<std::string>& overrides, unsigned threads) {
  if (agents != "focal" && agents != "all")
    throw ConfigError(fmt::format("agents {}: focal or all", quote_for_message(agents)));
  validate_thread_count(threads, "threads");  // 0..1024, as actseq label --threads, before any map is read
  const labeler::LabelerParams params = labeler_params(config, overrides);
  std::shared_ptr<MapHandle> handle;
  if (py::isinstance<MapHandle>(map_arg))
    handle = map_arg.cast<std::shared_ptr<MapHandle>>();
  else if (is_path(map_arg))
    handle = open_map(map_arg.cast<std::filesystem::path>());
  else
    throw ConfigError("map: an actseq.Map (read_map) or the path of a map file");

  data::Scene scene;
  if (is_path(tracks)) {
    const auto path = tracks.cast<std::filesystem::path>();
    const py::gil_scoped_release unlocked;
    scene = data::read_argoverse_csv(path);
  } else if (py::isinstance<py::dict>(tracks)) {
    scene = scene_from_columns(tracks.cast<py::dict>());
  } else {
    throw ConfigError("tracks: the path of an Argoverse CSV or a dict of columns track_id, t, x, y[, object_type]");
  }
  std::vector<labeler::TrackLabels> labelled;
  {
    const py::gil_scoped_release unlocked;
    labelled =
        labeler::label_scene(handle->loaded->graph, scene, params,
                             agents == "all" ? labeler::AgentSelection::all : labeler::AgentSelection::focal, threads);
  }
  py::list out;
  for (const labeler::TrackLabels& track : labelled) out.append(track_result(handle->loaded->graph, track));
  return out;
}

}  // namespace

void register_label(py::module_& module) {
  module.def("label", &label, py::arg("map"), py::arg("tracks"), py::kw_only(), py::arg("agents") = "focal",
             py::arg("config") = py::none(), py::arg("overrides") = std::vector<std::string>{}, py::arg("threads") = 0U,
             "Labels the tracks of a recording on a lane graph, as `actseq label` does (same parameters, same "
             "results).\n"
             "\n"
             "map: an actseq.Map or a map path. tracks: an Argoverse 1 forecasting CSV path, or a dict of columns\n"
             "(one row per sample) track_id (str or int), t (s), x, y (m) and optionally object_type ('AGENT', 'AV',\n"
             "'OTHERS'; default OTHERS), checked as the CSV reader checks rows. agents: 'focal' (the AGENT track;\n"
             "InputError without one) or 'all' (every track of at least track.min_duration_s). config: None, a dict\n"
             "or a JSON path of labeler parameters (actseq label --print-config); overrides: 'section.key=value'\n"
             "strings applied after it (actseq label --set).\n"
             "\n"
             "Returns one dict per labelled track, in file order: track_id, object_type, labelable, reason (the\n"
             "category, None when labelable), reason_detail, ordered (['c', 'll', 'c']), map_cut (None or a dict)\n"
             "and per step: t, x, y, vx, vy (smoothed, float64), lane (int32 lane index, -1 none), lane_id (str,\n"
             "'' none), action (int8 index into ACTIONS, NO_ACTION = -1 none: every step of an unlabelable track;\n"
             "check it before ACTIONS[action], where -1 would read 'lr'), confidence.");
}

}  // namespace actseq::python
