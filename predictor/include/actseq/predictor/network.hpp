// A trained network as the one inference path: predict, eval --model and the replay load a model folder into a
// Network and call predict on rasters. LibTorch stays in network.cpp (this header is plain C++).
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "actseq/predictor/batch_predictor.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/raster.hpp"

namespace actseq::predictor {

class Network final : public BatchPredictor {
 public:
  // The network of a trained model folder (model_folder.hpp: config.json and weights.pt; InputError naming the
  // file when one is missing, damaged or of another configuration), in eval mode. `threads`: LibTorch's thread
  // count, which is process-wide.
  static Network load(const std::filesystem::path& model_dir, unsigned threads);

  Network(Network&&) noexcept;
  Network& operator=(Network&&) noexcept;
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;
  ~Network() override;

  const ModelConfig& config() const;
  const RasterSpec& raster_spec() const override;
  std::string name() const override;  // the config's name
  // Softmax per step of the network's logits, no augmentation: n x 30 x 5 floats.
  std::vector<float> predict(std::span<const float> rasters, std::size_t n) override;

 private:
  struct Loaded;  // the config and the LibTorch module
  explicit Network(std::unique_ptr<Loaded> loaded);
  std::unique_ptr<Loaded> loaded_;
};

}  // namespace actseq::predictor
