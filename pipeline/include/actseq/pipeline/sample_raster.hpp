// `actseq raster`: one dataset sample drawn as the network sees it (5 frames x the paper's 7 layers, or the layers
// of a model config's raster) into a labelled PNG grid.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace actseq::pipeline {

struct SampleRasterRequest {
  std::filesystem::path dataset;
  std::string split = "train";
  std::size_t sample = 0;   // position in the split
  double rotation_deg = 0;  // the augmentation's turn, for looking at it
  int resolution_px = 128;
  // A model config (configs/*.json) whose raster to draw: its resolution, extent, input groups, forward offset and
  // lane layers (resolution_px is then ignored). Empty: the paper's raster at resolution_px.
  std::filesystem::path config;
  std::filesystem::path out;  // PNG, written atomically
};

struct SampleRaster {
  std::string sample_id;  // data::sample_id
  std::size_t agents = 0;
  int resolution_px = 0;
  std::string signals_note;       // predictor::missing_signals_note: the dataset has no signal states to draw
  std::size_t signal_states = 0;  // lane states drawn over the 20 observed steps (traffic-light layer)
};

// Checks the paths (the picture may not lie inside the dataset), the split and the sample's position (ConfigError
// naming the range), reads the config if one is named, then rasterizes and draws it: one column per layer of the
// spec, in buffer order (signed layers in the diverging colours).
SampleRaster draw_sample_raster(const SampleRasterRequest& request);

}  // namespace actseq::pipeline
