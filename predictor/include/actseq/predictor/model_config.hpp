// The network and training configuration of the predictor as one JSON file (configs/paper.json, configs/cpu.json):
// the raster it reads, the layer table, the head and the training schedule. Plain data without LibTorch, so
// configurations are checked (and tested under the sanitizers) before any tensor exists.
//
//   {"name": "cpu",
//    "raster": {"resolution_px": 64, "extent_m": 50, "inputs": {"target": true, "social": true, "map": true}},
//               optional: "forward_offset_m": 15, "lane_layers": {"direction": true, "turns": true,
//                                                                 "lane_change": true, "traffic_lights": false}
//    "layers": [{"type": "conv2d", "channels": 16, "kernel": 5, "stride": 2},
//               {"type": "maxpool2d"},
//               {"type": "conv3d", "channels": 32, "kernel": 3, "kernel_t": 3}, ...],
//    "hidden": [256], "dropout": 0.5, "batch_norm": true,
//    "training": {"batch_size": 64, "epochs": 50, "epoch_samples": 40000, "learning_rate": 1e-4,
//                 "lr_halve_every": 10, "augment": true, "max_rotation_deg": 5, "loader_workers": 1}}
//
// The tensor between layers is [batch, channels, time, height, width], time = the 5 observed frames. conv2d works
// on each frame alone (the frames share its weights: spatial features); conv3d convolves over time too, without
// padding in time, so kernel_t 3 turns 5 frames into 3 (early fusion) and 3 into 1 (late fusion); maxpool2d halves
// height and width. Every convolution is followed by batch norm (if enabled) and ReLU. The head flattens, applies
// `hidden` fully connected layers with ReLU and dropout, and ends in 30 x 5 logits (an independent softmax per step).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "actseq/predictor/raster.hpp"

namespace actseq::predictor {

inline constexpr std::size_t future_step_count = 30;

enum class LayerKind : std::uint8_t { conv2d, conv3d, maxpool2d };

struct LayerSpec {
  LayerKind kind = LayerKind::conv2d;
  int channels = 0;  // output channels (convolutions)
  int kernel = 3;    // spatial kernel, odd; padding kernel / 2 keeps the size at stride 1
  int kernel_t = 3;  // conv3d: temporal kernel, no temporal padding
  int stride = 1;    // spatial stride of a convolution
  bool operator==(const LayerSpec&) const = default;
};

struct TrainingSchedule {
  std::size_t batch_size = 64;
  std::size_t epochs = 50;
  std::size_t epoch_samples = 40000;   // fixed epoch length: samples drawn per epoch by weighted random sampling
  double learning_rate = 1e-4;         // Adam; the paper's value
  std::size_t lr_halve_every = 10;     // epochs; the paper's step decay
  bool augment = true;                 // random rotation of the raster
  double max_rotation_deg = 5.0;       // uniform in [-max, +max]
  std::size_t loader_workers = 1;      // raster threads beside the training threads
  std::size_t validation_samples = 0;  // 0: the whole validation split each epoch
  bool operator==(const TrainingSchedule&) const = default;
};

// Shape of the tensor after a layer (batch excluded).
struct FeatureShape {
  std::int64_t channels = 0;
  std::int64_t time = 0;
  std::int64_t height = 0;
  std::int64_t width = 0;
  std::int64_t elements() const { return channels * time * height * width; }
};

struct ModelConfig {
  std::string name = "unnamed";
  int resolution_px = 64;
  double extent_m = 50.0;
  InputGroups inputs;             // which parts of the input the network sees (step 8's ablation)
  double forward_offset_m = 0.0;  // the crop's centre ahead of the target (RasterSpec); 0 the paper's
  LaneLayers lane_layers;         // lane layers beyond the paper's (RasterSpec); all off the paper's
  std::vector<LayerSpec> layers;
  std::vector<int> hidden;  // widths of the fully connected layers before the output
  double dropout = 0.5;
  bool batch_norm = true;
  TrainingSchedule training;

  // The shapes after every layer; throws ConfigError (naming the layer) when one does not fit, e.g. a map pooled
  // below 1 pixel or a temporal kernel longer than the frames left.
  std::vector<FeatureShape> shapes() const;
  // ConfigError naming the key: resolution 8..512, extent finite in (0, 1000], forward offset in [0, extent / 2),
  // 1..64 layers, channels 1..1024, kernels odd 1..11, stride 1..4, hidden widths 1..8192, dropout [0, 1), schedule
  // values positive and sane.
  void validate() const;
  // The raster this network reads (resolution, extent, input groups, forward offset, lane layers; the rasterizer's
  // other defaults). Its channels_per_frame() is the network's input channel count.
  RasterSpec raster_spec() const;
  bool operator==(const ModelConfig&) const = default;
};

// Which keys a raster object may hold: a model config's "raster" (resolution_px, extent_m, inputs, forward_offset_m,
// lane_layers), or those and velocity_scale_mps (the Python module's raster dicts, Dataset(raster={...})).
enum class RasterKeys : std::uint8_t { model_config, with_velocity_scale };

// The one reader of a raster object, for config.json's "raster" and the Python module's dicts: the keys present
// replace `spec`'s fields. Strict: an unknown key or a wrong type is an InputError (without location) naming
// `where` and the key, e.g. `raster.inputs.social: expected true or false`. The values are not validated here.
RasterSpec read_raster_object(const nlohmann::json& object, const std::string& where, RasterKeys keys, RasterSpec spec);

// Strict reading: unknown or duplicate keys and wrong types are InputErrors naming `source` and the key; then
// validate(). Missing keys keep their defaults, except "layers", which is required.
ModelConfig parse_model_config(std::string_view json_text, const std::string& source);
ModelConfig read_model_config(const std::filesystem::path& path);
// Every field, in a stable key order: parse_model_config(format_model_config(c)) == c.
std::string format_model_config(const ModelConfig& config);

}  // namespace actseq::predictor
