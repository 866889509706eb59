#include "actseq/predictor/model_config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/strict_json.hpp"

namespace actseq::predictor {

namespace {

using nlohmann::json;

std::string_view to_string(LayerKind kind) {
  switch (kind) {
    case LayerKind::conv2d:
      return "conv2d";
    case LayerKind::conv3d:
      return "conv3d";
    case LayerKind::maxpool2d:
      return "maxpool2d";
  }
  return "?";
}

LayerKind parse_layer_kind(const std::string& text, const std::string& where) {
  for (LayerKind kind : {LayerKind::conv2d, LayerKind::conv3d, LayerKind::maxpool2d}) {
    if (text == to_string(kind)) return kind;
  }
  throw InputError(fmt::format("{}: unknown layer type \"{}\" (conv2d, conv3d, maxpool2d)", where, text));
}

void require(bool ok, const std::string& key, std::string_view what) {
  if (!ok) throw ConfigError(fmt::format("model config {}: {}", key, what));
}

// An integer that fits T, never one wrapped into it (4294967297 is not 1). InputError without location.
template <typename T>
T integer_of(const json& value) {
  if (!value.is_number_integer()) throw InputError("expected an integer");
  if (value.is_number_unsigned()) {
    if (value.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<T>::max()))
      throw InputError(
          fmt::format("{} is out of range (at most {})", value.get<std::uint64_t>(), std::numeric_limits<T>::max()));
    return static_cast<T>(value.get<std::uint64_t>());
  }
  const auto signed_value = value.get<std::int64_t>();
  if constexpr (std::is_unsigned_v<T>) {
    if (signed_value < 0) throw InputError("expected a non-negative integer");
  } else {
    if (signed_value < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
        signed_value > static_cast<std::int64_t>(std::numeric_limits<T>::max()))
      throw InputError(fmt::format("{} is out of range ({} to {})", signed_value, std::numeric_limits<T>::min(),
                                   std::numeric_limits<T>::max()));
  }
  return static_cast<T>(signed_value);
}

// Reads an object's keys into fields, refusing keys it does not know (a typo must not silently keep a default).
class ObjectReader {
 public:
  ObjectReader(const json& object, std::string where) : object_(object), where_(std::move(where)) {
    if (!object_.is_object()) throw InputError(fmt::format("{}: expected an object", where_));
  }
  ~ObjectReader() = default;
  ObjectReader(const ObjectReader&) = delete;
  ObjectReader& operator=(const ObjectReader&) = delete;

  const json* find(const std::string& key) {
    seen_.insert(key);
    auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  template <typename T>
  void read(const std::string& key, T& field) {
    const json* value = find(key);
    if (value == nullptr) return;
    try {
      if constexpr (std::is_same_v<T, bool>) {
        if (!value->is_boolean()) throw InputError("expected true or false");
        field = value->get<bool>();
      } else if constexpr (std::is_integral_v<T>) {
        field = integer_of<T>(*value);
      } else if constexpr (std::is_floating_point_v<T>) {
        if (!value->is_number()) throw InputError("expected a number");
        field = value->get<T>();
      } else {
        if (!value->is_string()) throw InputError("expected a string");
        field = value->get<std::string>();
      }
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}.{}: {}", where_, key, e.what()));
    }
  }
  // Call after reading every known key.
  void refuse_unknown() const {
    for (const auto& [key, value] : object_.items()) {
      if (seen_.count(key) == 0) throw InputError(fmt::format("{}: unknown key \"{}\"", where_, key));
    }
  }

 private:
  const json& object_;
  std::string where_;
  std::set<std::string> seen_;
};

LayerSpec parse_layer(const json& value, const std::string& where) {
  ObjectReader reader(value, where);
  LayerSpec layer;
  std::string type;
  reader.read("type", type);
  if (type.empty()) throw InputError(fmt::format("{}: missing \"type\"", where));
  layer.kind = parse_layer_kind(type, where);
  // A key the layer's type does not use would be dropped silently (and lost when the config is written back).
  const auto refuse = [&](const char* key) {
    if (reader.find(key) != nullptr) throw InputError(fmt::format("{}: a {} has no \"{}\"", where, type, key));
  };
  if (layer.kind == LayerKind::maxpool2d) {
    for (const char* key : {"channels", "kernel", "kernel_t", "stride"}) refuse(key);
  } else {
    reader.read("channels", layer.channels);
    reader.read("kernel", layer.kernel);
    reader.read("stride", layer.stride);
    if (layer.kind == LayerKind::conv3d) {
      reader.read("kernel_t", layer.kernel_t);
    } else {
      refuse("kernel_t");
    }
  }
  reader.refuse_unknown();
  if (layer.kind != LayerKind::maxpool2d && reader.find("channels") == nullptr) {
    throw InputError(fmt::format("{}: a {} needs \"channels\"", where, type));
  }
  return layer;
}

}  // namespace

std::vector<FeatureShape> ModelConfig::shapes() const {
  std::vector<FeatureShape> result;
  FeatureShape shape{static_cast<std::int64_t>(raster_spec().channels_per_frame()),
                     static_cast<std::int64_t>(raster_frame_count), resolution_px, resolution_px};
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const LayerSpec& layer = layers[i];
    const std::string key = fmt::format("layers[{}] ({})", i, to_string(layer.kind));
    if (layer.kind == LayerKind::maxpool2d) {
      require(shape.height >= 2 && shape.width >= 2, key,
              fmt::format("cannot pool a {}x{} map", shape.height, shape.width));
      shape.height /= 2;
      shape.width /= 2;
    } else {
      // padding kernel / 2: out = floor((in - 1) / stride) + 1
      shape.height = (shape.height - 1) / layer.stride + 1;
      shape.width = (shape.width - 1) / layer.stride + 1;
      shape.channels = layer.channels;
      if (layer.kind == LayerKind::conv3d) {
        require(layer.kernel_t <= shape.time, key,
                fmt::format("temporal kernel {} is longer than the {} frames left", layer.kernel_t, shape.time));
        shape.time -= layer.kernel_t - 1;
      }
    }
    result.push_back(shape);
  }
  return result;
}

RasterSpec ModelConfig::raster_spec() const {
  RasterSpec spec;
  spec.resolution_px = resolution_px;
  spec.extent_m = extent_m;
  spec.groups = inputs;
  spec.forward_offset_m = forward_offset_m;
  spec.lane_layers = lane_layers;
  return spec;
}

void ModelConfig::validate() const {
  require(!name.empty() && name.size() <= 64, "name", "must be 1 to 64 characters");
  require(resolution_px >= 8 && resolution_px <= 512, "raster.resolution_px", "must be in 8..512");
  require(std::isfinite(extent_m) && extent_m > 0 && extent_m <= 1000, "raster.extent_m", "must be in (0, 1000]");
  require(std::isfinite(forward_offset_m) && forward_offset_m >= 0 && forward_offset_m < extent_m / 2,
          "raster.forward_offset_m", "must be in [0, extent_m / 2) (the target stays inside the crop)");
  require(!layers.empty() && layers.size() <= 64, "layers", "must list 1 to 64 layers");
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const LayerSpec& layer = layers[i];
    if (layer.kind == LayerKind::maxpool2d) continue;
    const std::string key = fmt::format("layers[{}]", i);
    require(layer.channels >= 1 && layer.channels <= 1024, key + ".channels", "must be in 1..1024");
    require(layer.kernel >= 1 && layer.kernel <= 11 && layer.kernel % 2 == 1, key + ".kernel", "must be odd, 1..11");
    require(layer.stride >= 1 && layer.stride <= 4, key + ".stride", "must be in 1..4");
    if (layer.kind == LayerKind::conv3d) {
      require(layer.kernel_t >= 1 && layer.kernel_t <= 5, key + ".kernel_t", "must be in 1..5");
    }
  }
  require(hidden.size() <= 8, "hidden", "at most 8 fully connected layers");
  for (int width : hidden) require(width >= 1 && width <= 8192, "hidden", "widths must be in 1..8192");
  require(std::isfinite(dropout) && dropout >= 0 && dropout < 1, "dropout", "must be in [0, 1)");
  const TrainingSchedule& t = training;
  require(t.batch_size >= 1 && t.batch_size <= 4096, "training.batch_size", "must be in 1..4096");
  require(t.epochs >= 1 && t.epochs <= 10000, "training.epochs", "must be in 1..10000");
  require(t.epoch_samples >= 1 && t.epoch_samples <= 100'000'000, "training.epoch_samples", "must be in 1..1e8");
  require(std::isfinite(t.learning_rate) && t.learning_rate > 0 && t.learning_rate <= 1, "training.learning_rate",
          "must be in (0, 1]");
  require(t.lr_halve_every >= 1 && t.lr_halve_every <= 10000, "training.lr_halve_every", "must be in 1..10000");
  require(std::isfinite(t.max_rotation_deg) && t.max_rotation_deg >= 0 && t.max_rotation_deg <= 180,
          "training.max_rotation_deg", "must be in [0, 180]");
  require(t.loader_workers >= 1 && t.loader_workers <= 64, "training.loader_workers", "must be in 1..64");
  require(t.validation_samples <= 100'000'000, "training.validation_samples", "must be in 0..1e8");
  const std::vector<FeatureShape> all = shapes();  // throws for a layer that does not fit
  require(all.back().elements() <= 16'777'216, "layers", "the flattened features exceed 16M values");
}

RasterSpec read_raster_object(const json& object, const std::string& where, RasterKeys keys, RasterSpec spec) {
  ObjectReader r(object, where);
  r.read("resolution_px", spec.resolution_px);
  r.read("extent_m", spec.extent_m);
  if (keys == RasterKeys::with_velocity_scale) r.read("velocity_scale_mps", spec.velocity_scale_mps);
  if (const json* inputs = r.find("inputs")) {
    ObjectReader in(*inputs, where + ".inputs");
    in.read("target", spec.groups.target);
    in.read("social", spec.groups.social);
    in.read("map", spec.groups.map);
    in.refuse_unknown();
  }
  r.read("forward_offset_m", spec.forward_offset_m);
  if (const json* lane_layers = r.find("lane_layers")) {
    ObjectReader layers(*lane_layers, where + ".lane_layers");
    layers.read("direction", spec.lane_layers.direction);
    layers.read("turns", spec.lane_layers.turns);
    layers.read("lane_change", spec.lane_layers.lane_change);
    layers.read("traffic_lights", spec.lane_layers.traffic_lights);
    layers.refuse_unknown();
  }
  r.refuse_unknown();
  return spec;
}

ModelConfig parse_model_config(std::string_view json_text, const std::string& source) {
  json root;
  try {
    root = parse_json_strict(json_text, source);
  } catch (const json::parse_error& e) {
    throw InputError(source, std::nullopt, fmt::format("not valid JSON: {}", e.what()));
  }
  ModelConfig config;
  try {
    ObjectReader top(root, "config");
    top.read("name", config.name);
    if (const json* raster = top.find("raster")) {
      const RasterSpec spec = read_raster_object(*raster, "raster", RasterKeys::model_config, config.raster_spec());
      config.resolution_px = spec.resolution_px;
      config.extent_m = spec.extent_m;
      config.inputs = spec.groups;
      config.forward_offset_m = spec.forward_offset_m;
      config.lane_layers = spec.lane_layers;
    }
    const json* layers = top.find("layers");
    if (layers == nullptr || !layers->is_array()) throw InputError("config: \"layers\" (an array) is required");
    for (std::size_t i = 0; i < layers->size(); ++i) {
      config.layers.push_back(parse_layer((*layers)[i], fmt::format("layers[{}]", i)));
    }
    if (const json* hidden = top.find("hidden")) {
      if (!hidden->is_array()) throw InputError("config.hidden: expected an array of integers");
      for (const json& width : *hidden) {
        if (!width.is_number_integer()) throw InputError("config.hidden: expected an array of integers");
        try {
          config.hidden.push_back(integer_of<int>(width));
        } catch (const InputError& e) {
          throw InputError(fmt::format("config.hidden: {}", e.what()));
        }
      }
    }
    top.read("dropout", config.dropout);
    top.read("batch_norm", config.batch_norm);
    if (const json* training = top.find("training")) {
      ObjectReader t(*training, "training");
      t.read("batch_size", config.training.batch_size);
      t.read("epochs", config.training.epochs);
      t.read("epoch_samples", config.training.epoch_samples);
      t.read("learning_rate", config.training.learning_rate);
      t.read("lr_halve_every", config.training.lr_halve_every);
      t.read("augment", config.training.augment);
      t.read("max_rotation_deg", config.training.max_rotation_deg);
      t.read("loader_workers", config.training.loader_workers);
      t.read("validation_samples", config.training.validation_samples);
      t.refuse_unknown();
    }
    top.refuse_unknown();
  } catch (const InputError& e) {
    throw InputError(source, std::nullopt, e.what());
  } catch (const json::exception& e) {  // out-of-range integer conversions
    throw InputError(source, std::nullopt, e.what());
  }
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", source, e.what()));
  }
  return config;
}

ModelConfig read_model_config(const std::filesystem::path& path) {
  return parse_model_config(read_file(path), path.string());
}

std::string format_model_config(const ModelConfig& config) {
  json layers = json::array();
  for (const LayerSpec& layer : config.layers) {
    json entry = {{"type", to_string(layer.kind)}};
    if (layer.kind != LayerKind::maxpool2d) {
      entry["channels"] = layer.channels;
      entry["kernel"] = layer.kernel;
      entry["stride"] = layer.stride;
      if (layer.kind == LayerKind::conv3d) entry["kernel_t"] = layer.kernel_t;
    }
    layers.push_back(entry);
  }
  const TrainingSchedule& t = config.training;
  json raster = {
      {"resolution_px", config.resolution_px},
      {"extent_m", config.extent_m},
      {"inputs", {{"target", config.inputs.target}, {"social", config.inputs.social}, {"map", config.inputs.map}}}};
  // Written only when set, so the model folders of the paper's raster keep the bytes they had before these options.
  if (config.forward_offset_m != 0) raster["forward_offset_m"] = config.forward_offset_m;
  if (config.lane_layers != LaneLayers{}) {
    const LaneLayers& l = config.lane_layers;
    raster["lane_layers"] = {{"direction", l.direction},
                             {"turns", l.turns},
                             {"lane_change", l.lane_change},
                             {"traffic_lights", l.traffic_lights}};
  }
  json root = {{"name", config.name},
               {"raster", raster},
               {"layers", layers},
               {"hidden", config.hidden},
               {"dropout", config.dropout},
               {"batch_norm", config.batch_norm},
               {"training",
                {{"batch_size", t.batch_size},
                 {"epochs", t.epochs},
                 {"epoch_samples", t.epoch_samples},
                 {"learning_rate", t.learning_rate},
                 {"lr_halve_every", t.lr_halve_every},
                 {"augment", t.augment},
                 {"max_rotation_deg", t.max_rotation_deg},
                 {"loader_workers", t.loader_workers},
                 {"validation_samples", t.validation_samples}}}};
  return root.dump(2) + "\n";
}

}  // namespace actseq::predictor
