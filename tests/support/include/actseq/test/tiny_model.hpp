// The tests' tiny action network: 16 px rasters and a few thousand weights, so it trains on a handful of samples in
// about a second. One definition for every test that trains, loads or predicts with a model.
#pragma once

#include <string>
#include <string_view>

namespace actseq::test {

// The model config JSON; `training` is the text of its "training" object (e.g. R"({"batch_size": 8})"), sized by
// each test to its data, or empty for the config's defaults.
inline std::string tiny_model_config(std::string_view training = {}) {
  std::string text = R"({
  "name": "tiny",
  "raster": {"resolution_px": 16, "extent_m": 50},
  "layers": [{"type": "conv2d", "channels": 4, "kernel": 3, "stride": 2},
             {"type": "conv3d", "channels": 4, "kernel": 3, "kernel_t": 3},
             {"type": "maxpool2d"},
             {"type": "conv3d", "channels": 8, "kernel": 3, "kernel_t": 3}],
  "hidden": [16])";
  if (!training.empty()) {
    text += ",\n  \"training\": ";
    text += training;
  }
  return text + "\n}";
}

}  // namespace actseq::test
