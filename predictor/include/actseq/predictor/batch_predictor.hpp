// Any predictor that reads rasters: rasters in, per-step action probabilities out. The network (predictor_torch),
// foreign models and test doubles implement it; predict, eval --model and the replay call it.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "actseq/predictor/raster.hpp"

namespace actseq::predictor {

class BatchPredictor {
 public:
  virtual ~BatchPredictor() = default;
  virtual const RasterSpec& raster_spec() const = 0;
  // What reports call the model ("cpu": a network's config name).
  virtual std::string name() const = 0;
  // `rasters` holds n samples back to back (raster_spec().floats_per_sample() each, the rasterizer's layout).
  // Returns n x 30 x 5 probabilities, step-major per sample, each step a distribution.
  virtual std::vector<float> predict(std::span<const float> rasters, std::size_t n) = 0;
};

}  // namespace actseq::predictor
