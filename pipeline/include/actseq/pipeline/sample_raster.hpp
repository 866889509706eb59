// `actseq raster`: one dataset sample drawn as the network sees it (5 frames x 7 layers) into a labelled PNG grid.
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
  std::filesystem::path out;  // PNG, written atomically
};

struct SampleRaster {
  std::string sample_id;  // data::sample_id
  std::size_t agents = 0;
  int resolution_px = 0;
};

// Checks the paths (the picture may not lie inside the dataset), the split and the sample's position (ConfigError
// naming the range), then rasterizes and draws it.
SampleRaster draw_sample_raster(const SampleRasterRequest& request);

}  // namespace actseq::pipeline
