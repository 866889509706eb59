// The action-sequence network of the paper (sec. "Network Architecture"), built from a ModelConfig: 2D convolutions
// for space, 3D convolutions for early and late temporal fusion, a fully connected head to 30 x 5 logits.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "actseq/predictor/model_config.hpp"

namespace actseq::predictor {

class ActionNetImpl : public torch::nn::Module {
 public:
  explicit ActionNetImpl(const ModelConfig& config);

  // input: [batch, 5 frames, 7 channels, H, W] float (the rasterizer's layout, samples back to back).
  // Returns logits [batch, 30, 5]: softmax over the last dimension gives each future step's class probabilities.
  torch::Tensor forward(const torch::Tensor& input);

  const ModelConfig& config() const { return config_; }
  std::int64_t parameter_count() const;

 private:
  struct Layer {
    LayerKind kind;
    torch::nn::AnyModule conv;  // Conv2d or Conv3d; empty for pooling
    torch::nn::AnyModule norm;  // BatchNorm2d or BatchNorm3d; empty without batch norm
  };
  ModelConfig config_;
  std::vector<Layer> layers_;
  std::vector<torch::nn::Linear> hidden_;
  torch::nn::Dropout dropout_{nullptr};
  torch::nn::Linear output_{nullptr};
};
TORCH_MODULE(ActionNet);

}  // namespace actseq::predictor
