// actseq.Dataset: the samples of one split of a dataset folder, each with its raster drawn by the C++ rasterizer
// (the network's input, float32 [frames, layers, H, W]) into a numpy array, its 30 future labels, SUMO truth where
// the dataset has it and its metadata. Picklable (it pickles as its path, split and raster), so
// torch.utils.data.DataLoader's worker processes re-open it.
#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/raster.hpp"
#include "actseq/predictor/torchscript_spec.hpp"
#include "bindings.hpp"

namespace actseq::python {

namespace {

// A Python value as JSON, for the raster reader the model configs use: bool, int, float, str, None, dicts with string
// keys and lists or tuples of these. A numpy scalar or any other object is a ConfigError naming where it is.
nlohmann::json json_of(const py::handle& value, const std::string& where) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();  // before int: True is an int in Python
  if (py::isinstance<py::int_>(value)) {
    try {
      return value.cast<std::int64_t>();
    } catch (const py::cast_error&) {
      throw ConfigError(fmt::format("{}: {} does not fit a 64-bit integer", where, py::str(value).cast<std::string>()));
    }
  }
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json object = nlohmann::json::object();
    for (const auto& [key, item] : value.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key)) throw ConfigError(fmt::format("{}: keys must be strings", where));
      const auto name = key.cast<std::string>();
      object[name] = json_of(item, fmt::format("{}.{}", where, name));
    }
    return object;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    nlohmann::json array = nlohmann::json::array();
    for (const py::handle item : value) array.push_back(json_of(item, where + "[]"));
    return array;
  }
  throw ConfigError(fmt::format("{}: a {} is not a JSON value (bool, int, float, str, dict, list)", where,
                                py::type::of(value).attr("__name__").cast<std::string>()));
}

// A raster dict, read as a model config's "raster" object is (predictor::read_raster_object) plus
// velocity_scale_mps; a wrong key or type is a usage error here (an argument, not a file).
predictor::RasterSpec spec_from_dict(const py::dict& dict) {
  predictor::RasterSpec spec;
  try {
    spec = predictor::read_raster_object(json_of(dict, "raster"), "raster", predictor::RasterKeys::with_velocity_scale,
                                         predictor::RasterSpec{});
  } catch (const InputError& e) {
    throw ConfigError(e.what());
  }
  spec.validate();
  return spec;
}

py::dict spec_dict(const predictor::RasterSpec& spec) {
  py::dict inputs, lane_layers, out;
  inputs["target"] = spec.groups.target;
  inputs["social"] = spec.groups.social;
  inputs["map"] = spec.groups.map;
  lane_layers["direction"] = spec.lane_layers.direction;
  lane_layers["turns"] = spec.lane_layers.turns;
  lane_layers["lane_change"] = spec.lane_layers.lane_change;
  lane_layers["traffic_lights"] = spec.lane_layers.traffic_lights;
  out["resolution_px"] = spec.resolution_px;
  out["extent_m"] = spec.extent_m;
  out["velocity_scale_mps"] = spec.velocity_scale_mps;
  out["forward_offset_m"] = spec.forward_offset_m;
  out["inputs"] = inputs;
  out["lane_layers"] = lane_layers;
  return out;
}

// The raster a model config file or model folder asks for: actseq's network (config.json, configs/cpu.json) or a
// TorchScript model (torchscript.json, torchscript_spec.hpp), told apart by file name as ModelFolder does.
predictor::RasterSpec spec_of_model(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  if (fs::is_directory(path)) {
    const bool network = fs::exists(path / "config.json");
    const bool torchscript = fs::exists(path / "torchscript.json");
    if (network && torchscript)
      throw InputError(path.string(), std::nullopt,
                       "holds both config.json (actseq's network) and torchscript.json (a TorchScript model): one "
                       "model per folder");
    if (torchscript) return predictor::read_torchscript_spec(path / "torchscript.json").raster;
    return predictor::read_model_config(path / "config.json").raster_spec();
  }
  if (path.filename() == "torchscript.json") return predictor::read_torchscript_spec(path).raster;
  return predictor::read_model_config(path).raster_spec();
}

// None: the paper's raster (128 px over 50 m, 7 layers); a dict; or the path of a model config file
// (configs/cpu.json) or a model folder (actseq's network or a TorchScript model), whose raster the model reads.
predictor::RasterSpec raster_spec(const py::object& raster) {
  if (raster.is_none()) return {};
  if (py::isinstance<py::dict>(raster)) return spec_from_dict(raster.cast<py::dict>());
  if (py::isinstance<py::str>(raster) || py::hasattr(raster, "__fspath__"))
    return spec_of_model(raster.cast<std::filesystem::path>());
  throw ConfigError(
      "raster: None (the paper's), a dict (resolution_px, extent_m, inputs, forward_offset_m, "
      "lane_layers, velocity_scale_mps) or the path of a model config, model folder or TorchScript model folder");
}

py::array_t<std::int64_t> label_array(const std::vector<data::Action>& labels) {
  std::vector<std::int64_t> values(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) values[i] = static_cast<std::int64_t>(labels[i]);
  return owning_array(std::move(values));
}

class Dataset {
 public:
  Dataset(std::filesystem::path root, std::string split, const py::object& raster, double rotation_deg)
      : root_(std::move(root)),
        split_(std::move(split)),
        rotation_deg_(rotation_deg),
        reader_(std::make_unique<data::DatasetReader>(root_)),
        maps_(std::make_unique<predictor::MapCache>(*reader_)),
        rasterizer_(raster_spec(raster)) {
    size_ = reader_->size(split_);  // ConfigError naming the splits it has
    if (!(rotation_deg >= -180 && rotation_deg <= 180))
      throw ConfigError(fmt::format("rotation_deg {}: must be in [-180, 180]", rotation_deg));
  }

  std::size_t size() const { return size_; }
  const std::filesystem::path& root() const { return root_; }
  const std::string& split() const { return split_; }
  double rotation_deg() const { return rotation_deg_; }
  const predictor::RasterSpec& spec() const { return rasterizer_.spec(); }
  const data::DatasetReader& reader() const { return *reader_; }

  std::size_t position(py::ssize_t index) const {
    const auto n = static_cast<py::ssize_t>(size_);
    if (index < -n || index >= n) throw py::index_error(fmt::format("sample {} of {} in '{}'", index, n, split_));
    return static_cast<std::size_t>(index < 0 ? index + n : index);
  }

  std::vector<py::ssize_t> shape() const {
    const predictor::RasterSpec& s = spec();
    return {static_cast<py::ssize_t>(predictor::raster_frame_count), static_cast<py::ssize_t>(s.channels_per_frame()),
            s.resolution_px, s.resolution_px};
  }

  // The sample and, when `raster` is given, its raster drawn into it (without the GIL: DataLoader threads and
  // processes draw in parallel).
  data::Sample read(std::size_t i, float* raster, double rotation_deg) const {
    const py::gil_scoped_release unlocked;
    data::Sample sample = reader_->get(split_, i);
    if (raster != nullptr) {
      // As training draws it, traffic-light states included; a state per call: threads draw at once.
      predictor::SampleDrawState drawn;
      predictor::draw_sample(rasterizer_, *maps_, sample, rotation_deg * std::numbers::pi / 180,
                             std::span<float>(raster, spec().floats_per_sample()), drawn);
    }
    return sample;
  }

  py::array_t<float> raster(py::ssize_t index, std::optional<double> rotation_deg) const {
    py::array_t<float> out(shape());
    read(position(index), out.mutable_data(), rotation_deg.value_or(rotation_deg_));
    return out;
  }

  py::dict item(py::ssize_t index, bool with_raster) const {
    const std::size_t i = position(index);
    py::array_t<float> raster;
    if (with_raster) raster = py::array_t<float>(shape());
    const data::Sample sample = read(i, with_raster ? raster.mutable_data() : nullptr, rotation_deg_);
    py::dict out;
    if (with_raster) out["raster"] = raster;
    out["labels"] = label_array(sample.future_labels);
    // Always there so that a batch mixing samples with and without SUMO truth collates: NO_ACTION (-1) where none.
    out["truth"] = sample.truth_labels
                       ? label_array(*sample.truth_labels)
                       : owning_array(std::vector<std::int64_t>(sample.future_labels.size(), std::int64_t{-1}));
    out["has_truth"] = sample.truth_labels.has_value();
    out["index"] = i;
    out["id"] = data::sample_id(sample);
    out["scene"] = sample.scene;
    out["target_id"] = sample.target_id;
    out["t0_s"] = sample.t0_s;
    out["map_key"] = sample.map_key;
    out["origin"] = owning_array(std::vector<double>{sample.origin_x_m, sample.origin_y_m});
    out["weight_class"] = static_cast<int>(data::weight_class(sample.future_labels));
    out["agents"] = sample.agents.size();
    std::vector<float> future;
    for (const auto& p : sample.future_positions) future.insert(future.end(), {p.x_m, p.y_m});
    out["future_positions"] =
        owning_array(std::move(future), {static_cast<py::ssize_t>(sample.future_positions.size()), 2});
    // The target's smoothed observed states (x, y relative to origin; vx, vy global), NaN where it is absent.
    const data::AgentHistory& target = sample.target_agent();
    std::vector<float> history;
    for (const auto& state : target.observed) {
      if (state)
        history.insert(history.end(), {state->x_m, state->y_m, state->vx_mps, state->vy_mps});
      else
        history.insert(history.end(), 4, std::numeric_limits<float>::quiet_NaN());
    }
    out["target_history"] = owning_array(std::move(history), {static_cast<py::ssize_t>(target.observed.size()), 4});
    return out;
  }

 private:
  std::filesystem::path root_;
  std::string split_;
  double rotation_deg_ = 0;
  std::unique_ptr<data::DatasetReader> reader_;
  std::unique_ptr<predictor::MapCache> maps_;  // refers to *reader_
  predictor::Rasterizer rasterizer_;
  std::size_t size_ = 0;
};

}  // namespace

void register_dataset(py::module_& module) {
  py::class_<Dataset>(
      module, "Dataset",
      "The samples of one split of an actseq dataset folder (actseq dataset build), as a map-style dataset.\n"
      "\n"
      "Dataset(path, split='train', raster=None, rotation_deg=0.0). raster: None for the paper's raster (5 frames\n"
      "x 7 layers, 128 x 128 px over 50 x 50 m), a dict of its fields (keys of a model config's \"raster\":\n"
      "resolution_px, extent_m, inputs {target, social, map}, forward_offset_m, lane_layers {direction, turns,\n"
      "lane_change, traffic_lights}, and velocity_scale_mps), or the path of a model config file, an actseq model\n"
      "folder or a TorchScript model folder (its torchscript.json), whose raster to draw. rotation_deg turns every\n"
      "raster as the training augmentation does.\n"
      "\n"
      "dataset[i] is a dict: raster (float32 [frames, layers, H, W], the C++ rasterizer's bytes), labels (int64\n"
      "[30], index into ACTIONS), truth (int64 [30]: SUMO truth, all\n"
      "NO_ACTION where the sample has none), has_truth (bool), index, id, scene,\n"
      "target_id, t0_s, map_key, origin (float64 [2], map frame), weight_class (0 plain, 1 turn, 2 lane change),\n"
      "agents, future_positions (float32 [30, 2] relative to origin), target_history (float32 [20, 4]: x, y, vx,\n"
      "vy). It pickles as (path, split, raster, rotation_deg), so DataLoader workers re-open it.")
      .def(py::init<std::filesystem::path, std::string, const py::object&, double>(), py::arg("path"),
           py::arg("split") = "train", py::arg("raster") = py::none(), py::arg("rotation_deg") = 0.0)
      .def("__len__", &Dataset::size)
      .def(
          "__getitem__", [](const Dataset& d, py::ssize_t i) { return d.item(i, true); }, py::arg("index"))
      .def(
          "sample", [](const Dataset& d, py::ssize_t i) { return d.item(i, false); }, py::arg("index"),
          "dataset[i] without the raster (cheap: labels and metadata)")
      .def("raster", &Dataset::raster, py::arg("index"), py::arg("rotation_deg") = py::none(),
           "The raster of sample i alone, turned by rotation_deg (default: the dataset's)")
      .def_property_readonly("path", [](const Dataset& d) { return d.root().string(); })
      .def_property_readonly("split", &Dataset::split)
      .def_property_readonly("rotation_deg", &Dataset::rotation_deg)
      .def_property_readonly(
          "splits", [](const Dataset& d) { return d.reader().splits(); }, "Every split of the folder")
      .def_property_readonly(
          "raster_spec", [](const Dataset& d) { return spec_dict(d.spec()); },
          "The raster drawn, every field (a dict Dataset(raster=...) takes back)")
      .def_property_readonly(
          "channels",
          [](const Dataset& d) {
            std::vector<std::string> names;
            for (const predictor::RasterChannel c : d.spec().channels()) names.emplace_back(predictor::to_string(c));
            return names;
          },
          "A frame's layers in raster order ('lanes', 'target', 'target vx', ...)")
      .def_property_readonly(
          "shape", [](const Dataset& d) { return py::tuple(py::cast(d.shape())); },
          "(frames, layers, H, W) of every raster")
      .def_property_readonly(
          "content_hash", [](const Dataset& d) { return d.reader().manifest().content_hash; },
          "The manifest's content hash (a predictions file names the dataset by it)")
      .def(
          "sampling_weights",
          [](const Dataset& d, double plain, double turn, double lane_change) {
            const data::SamplingWeights weights{plain, turn, lane_change};
            weights.validate();
            return owning_array(d.reader().sampling_weights(d.split(), weights));
          },
          py::arg("plain") = 1.0, py::arg("turn") = 3.0, py::arg("lane_change") = 10.0,
          "float64 [len]: the paper's weighted sampling (x3 a turn, x10 a lane change in the horizon), for "
          "torch.utils.data.WeightedRandomSampler")
      .def("__repr__",
           [](const Dataset& d) {
             return fmt::format("<actseq.Dataset {} split '{}': {} samples, raster {}x{}x{}x{}>", d.root().string(),
                                d.split(), d.size(), d.shape()[0], d.shape()[1], d.shape()[2], d.shape()[3]);
           })
      .def(py::pickle(
          [](const Dataset& d) {
            return py::make_tuple(d.root().string(), d.split(), spec_dict(d.spec()), d.rotation_deg());
          },
          [](const py::tuple& state) {
            if (state.size() != 4) throw ConfigError("actseq.Dataset: a pickled state of another version");
            return Dataset(state[0].cast<std::filesystem::path>(), state[1].cast<std::string>(), state[2],
                           state[3].cast<double>());
          }));
}

}  // namespace actseq::python
