// What a foreign (TorchScript) model expects and gives: torchscript.json, the raster specification and output contract
// of a TorchScript model folder (model_folder.hpp). Plain C++ without LibTorch, so a specification is checked (and
// tested under the sanitizers) before any model is loaded; Network::load (network.hpp) holds the model to it.
//
// torchscript.json:
//   {"name": "my-net",
//    "input": {"resolution_px": 64, "extent_m": 50, "forward_offset_m": 0,
//              "inputs": {"target": true, "social": true, "map": true},
//              "frames": [0, 4, 9, 14, 19],
//              "layers": ["lanes", "target", "target vx", "target vy", "others", "others vx", "others vy"]},
//    "output": "logits"}
// The model's forward takes one float32 tensor [batch, 5 frames, layers, resolution_px, resolution_px], the
// rasterizer's layout (raster.hpp: frame f at observed step frames[f], layers in the listed order, row 0 ahead), and
// returns [batch, 30, 5]: per future step (0.1 s .. 3.0 s) the classes c, tl, tr, ll, lr, either as logits (a softmax
// per step gives the probabilities; what actseq's own network outputs) or as probabilities (each step sums to 1).
// "frames" must be the rasterizer's five steps and "layers" the rasterizer's order for the layers it lists: the paper's
// seven, then any of the lane layers (lane direction x/y, turn left/straight/right, lane change, traffic light), all
// of a group or none. "forward_offset_m" (default 0) and "inputs" (default all on) are as in config.json's "raster";
// "name" (1 to 64 characters) is what reports call the model.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "actseq/predictor/raster.hpp"

namespace actseq::predictor {

// What a model's [batch, 30, 5] output holds.
enum class ModelOutput : std::uint8_t { logits, probabilities };

struct TorchScriptSpec {
  std::string name = "torchscript";
  RasterSpec raster;  // the rasterizer's defaults for what the file does not set
  ModelOutput output = ModelOutput::logits;
  bool operator==(const TorchScriptSpec& other) const;
};

// Strict reading: unknown or duplicate keys, wrong types, a frame list or layer list the rasterizer does not draw are
// InputErrors naming `source` and the key; a value out of range is a ConfigError naming them (RasterSpec::validate).
// "input" and its "resolution_px", "extent_m", "frames" and "layers" are required, so a file states its shape.
TorchScriptSpec parse_torchscript_spec(std::string_view json_text, const std::string& source);
TorchScriptSpec read_torchscript_spec(const std::filesystem::path& path);
// Every field; parse_torchscript_spec(format_torchscript_spec(s)) == s.
std::string format_torchscript_spec(const TorchScriptSpec& spec);

}  // namespace actseq::predictor
