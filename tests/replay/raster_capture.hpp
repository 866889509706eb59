// A network stand-in for replay tests: keeps every raster the replay draws, answers uniform probabilities.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/predictor/batch_predictor.hpp"
#include "actseq/replay/ego_interface.hpp"

namespace actseq::test {

class RasterCapture final : public predictor::BatchPredictor {
 public:
  explicit RasterCapture(predictor::RasterSpec spec) : spec_(spec) {}
  const predictor::RasterSpec& raster_spec() const override { return spec_; }
  std::string name() const override { return "capture"; }
  std::vector<float> predict(std::span<const float> rasters, std::size_t n) override {
    const std::size_t floats = spec_.floats_per_sample();
    for (std::size_t i = 0; i < n; ++i) {
      const std::span<const float> one = rasters.subspan(i * floats, floats);
      this->rasters.emplace_back(one.begin(), one.end());
    }
    return std::vector<float>(n * replay::kReplayFutureSteps * data::action_count, 1.0F / data::action_count);
  }
  std::vector<std::vector<float>> rasters;  // in the order of the replay record's predictions

 private:
  predictor::RasterSpec spec_;
};

// One frame's traffic-light layer of a raster.
inline std::vector<float> traffic_light_layer(const predictor::RasterSpec& spec, const std::vector<float>& raster,
                                              std::size_t frame) {
  const std::size_t first = predictor::layer_offset(spec, frame, predictor::RasterChannel::traffic_light);
  const std::span<const float> layer = std::span<const float>(raster).subspan(first, spec.pixels_per_layer());
  return {layer.begin(), layer.end()};
}

}  // namespace actseq::test
