#include "actseq/predictor/torchscript_spec.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/strict_json.hpp"

namespace actseq::predictor {

namespace {

using nlohmann::json;

// Every layer a frame can hold, by its name (raster.hpp's to_string).
std::vector<RasterChannel> all_channels() {
  std::vector<RasterChannel> channels;
  for (auto k = 0; k <= static_cast<int>(RasterChannel::traffic_light); ++k)
    channels.push_back(static_cast<RasterChannel>(k));
  return channels;
}

// The keys of an object the reader knows; any other is refused (a typo must not keep a default silently).
void refuse_unknown(const json& object, const std::string& where, std::initializer_list<std::string_view> known) {
  for (const auto& [key, value] : object.items()) {
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw InputError(fmt::format("{}: unknown key \"{}\"", where, key));
  }
}

const json& required(const json& object, const std::string& key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) throw InputError(fmt::format("{}: \"{}\" is required", where, key));
  return *it;
}

double number_of(const json& value, const std::string& where) {
  if (!value.is_number()) throw InputError(fmt::format("{}: expected a number", where));
  return value.get<double>();
}

bool bool_of(const json& value, const std::string& where) {
  if (!value.is_boolean()) throw InputError(fmt::format("{}: expected true or false", where));
  return value.get<bool>();
}

std::vector<std::string> channel_names(const std::vector<RasterChannel>& channels) {
  std::vector<std::string> names;
  names.reserve(channels.size());
  for (const RasterChannel c : channels) names.emplace_back(to_string(c));
  return names;
}

// The lane layers a layer list switches on; then the list must be exactly what the rasterizer draws for them.
LaneLayers lane_layers_of(const json& layers, RasterSpec spec) {
  if (!layers.is_array()) throw InputError("input.layers: expected an array of layer names");
  std::vector<RasterChannel> listed;
  const std::vector<RasterChannel> every = all_channels();
  for (const json& entry : layers) {
    if (!entry.is_string()) throw InputError("input.layers: expected an array of layer names");
    const auto known = std::find_if(every.begin(), every.end(),
                                    [&](RasterChannel c) { return to_string(c) == entry.get<std::string>(); });
    if (known == every.end())
      throw InputError(fmt::format("input.layers: unknown layer \"{}\" (the rasterizer draws: {})",
                                   entry.get<std::string>(), fmt::join(channel_names(every), ", ")));
    listed.push_back(*known);
  }
  const auto lists = [&](RasterChannel c) { return std::find(listed.begin(), listed.end(), c) != listed.end(); };
  LaneLayers& on = spec.lane_layers;
  on.direction = lists(RasterChannel::lane_direction_x) || lists(RasterChannel::lane_direction_y);
  on.turns = lists(RasterChannel::turn_left) || lists(RasterChannel::turn_straight) || lists(RasterChannel::turn_right);
  on.lane_change = lists(RasterChannel::lane_change);
  on.traffic_lights = lists(RasterChannel::traffic_light);
  if (listed != spec.channels())
    throw InputError(fmt::format(
        "input.layers: the rasterizer draws these layers in this order: {} (the paper's seven, then whole groups of "
        "lane layers); the file lists {}",
        fmt::join(channel_names(spec.channels()), ", "), fmt::join(channel_names(listed), ", ")));
  return on;
}

void check_frames(const json& frames) {
  std::vector<std::size_t> steps;
  if (frames.is_array()) {
    for (const json& step : frames) {
      if (!step.is_number_unsigned()) {
        steps.clear();
        break;
      }
      steps.push_back(step.get<std::size_t>());
    }
  }
  if (!std::equal(steps.begin(), steps.end(), raster_frame_steps.begin(), raster_frame_steps.end()))
    throw InputError(
        fmt::format("input.frames: the rasterizer draws the observed steps [{}] (t = -1.9 .. 0 s); the "
                    "file has {}",
                    fmt::join(raster_frame_steps, ", "), frames.dump()));
}

}  // namespace

bool TorchScriptSpec::operator==(const TorchScriptSpec& other) const {
  const RasterSpec& a = raster;
  const RasterSpec& b = other.raster;
  return name == other.name && output == other.output && a.resolution_px == b.resolution_px &&
         a.extent_m == b.extent_m && a.groups == b.groups && a.velocity_scale_mps == b.velocity_scale_mps &&
         a.forward_offset_m == b.forward_offset_m && a.lane_layers == b.lane_layers;
}

TorchScriptSpec parse_torchscript_spec(std::string_view json_text, const std::string& source) {
  json root;
  try {
    root = parse_json_strict(json_text, source);
  } catch (const json::parse_error& e) {
    throw InputError(source, std::nullopt, fmt::format("not valid JSON: {}", e.what()));
  }
  TorchScriptSpec spec;
  try {
    if (!root.is_object()) throw InputError("expected a JSON object");
    refuse_unknown(root, "torchscript", {"name", "input", "output"});
    if (const auto name = root.find("name"); name != root.end()) {
      if (!name->is_string() || name->get<std::string>().empty() || name->get<std::string>().size() > 64)
        throw InputError("name: expected 1 to 64 characters");
      spec.name = name->get<std::string>();
    }
    const json& input = required(root, "input", "torchscript");
    if (!input.is_object()) throw InputError("input: expected an object");
    refuse_unknown(input, "input", {"resolution_px", "extent_m", "forward_offset_m", "inputs", "frames", "layers"});
    const json& resolution = required(input, "resolution_px", "input");
    if (!resolution.is_number_integer() || resolution.get<std::int64_t>() < 8 || resolution.get<std::int64_t>() > 512)
      throw InputError("input.resolution_px: expected an integer in 8..512");
    spec.raster.resolution_px = resolution.get<int>();
    spec.raster.extent_m = number_of(required(input, "extent_m", "input"), "input.extent_m");
    if (const auto offset = input.find("forward_offset_m"); offset != input.end())
      spec.raster.forward_offset_m = number_of(*offset, "input.forward_offset_m");
    if (const auto inputs = input.find("inputs"); inputs != input.end()) {
      if (!inputs->is_object()) throw InputError("input.inputs: expected an object");
      refuse_unknown(*inputs, "input.inputs", {"target", "social", "map"});
      InputGroups& groups = spec.raster.groups;
      if (inputs->contains("target")) groups.target = bool_of(inputs->at("target"), "input.inputs.target");
      if (inputs->contains("social")) groups.social = bool_of(inputs->at("social"), "input.inputs.social");
      if (inputs->contains("map")) groups.map = bool_of(inputs->at("map"), "input.inputs.map");
    }
    check_frames(required(input, "frames", "input"));
    spec.raster.lane_layers = lane_layers_of(required(input, "layers", "input"), spec.raster);
    const json& output = required(root, "output", "torchscript");
    if (output == "logits") {
      spec.output = ModelOutput::logits;
    } else if (output == "probabilities") {
      spec.output = ModelOutput::probabilities;
    } else {
      throw InputError(fmt::format("output: expected \"logits\" or \"probabilities\", not {}", output.dump()));
    }
  } catch (const InputError& e) {
    throw InputError(source, std::nullopt, e.what());
  }
  try {
    spec.raster.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: input: {}", source, e.what()));
  }
  return spec;
}

TorchScriptSpec read_torchscript_spec(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError(path.string(), std::nullopt, "missing: a TorchScript model folder describes its model in it");
  return parse_torchscript_spec(read_file(path), path.string());
}

std::string format_torchscript_spec(const TorchScriptSpec& spec) {
  const RasterSpec& r = spec.raster;
  const json input = {{"resolution_px", r.resolution_px},
                      {"extent_m", r.extent_m},
                      {"forward_offset_m", r.forward_offset_m},
                      {"inputs", {{"target", r.groups.target}, {"social", r.groups.social}, {"map", r.groups.map}}},
                      {"frames", raster_frame_steps},
                      {"layers", channel_names(r.channels())}};
  const json root = {{"name", spec.name},
                     {"input", input},
                     {"output", spec.output == ModelOutput::logits ? "logits" : "probabilities"}};
  return root.dump(2) + "\n";
}

}  // namespace actseq::predictor
