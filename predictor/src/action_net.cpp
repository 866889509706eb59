#include "actseq/predictor/action_net.hpp"

#include <fmt/format.h>

#include "actseq/data/action.hpp"

namespace actseq::predictor {

namespace nn = torch::nn;

ActionNetImpl::ActionNetImpl(const ModelConfig& config) : config_(config) {
  config_.validate();
  const std::vector<FeatureShape> shapes = config_.shapes();
  std::int64_t in_channels = static_cast<std::int64_t>(config_.raster_spec().channels_per_frame());
  for (std::size_t i = 0; i < config_.layers.size(); ++i) {
    const LayerSpec& spec = config_.layers[i];
    Layer layer{spec.kind, {}, {}};
    const std::string name = fmt::format("layer{}", i);
    const std::int64_t k = spec.kernel;
    if (spec.kind == LayerKind::conv2d) {
      // No bias before batch norm: the norm's shift replaces it.
      auto conv = register_module(name, nn::Conv2d(nn::Conv2dOptions(in_channels, spec.channels, k)
                                                       .stride(spec.stride)
                                                       .padding(k / 2)
                                                       .bias(!config_.batch_norm)));
      layer.conv = nn::AnyModule(conv);
      if (config_.batch_norm)
        layer.norm = nn::AnyModule(register_module(name + "_norm", nn::BatchNorm2d(spec.channels)));
    } else if (spec.kind == LayerKind::conv3d) {
      auto conv = register_module(name, nn::Conv3d(nn::Conv3dOptions(in_channels, spec.channels, {spec.kernel_t, k, k})
                                                       .stride({1, spec.stride, spec.stride})
                                                       .padding({0, k / 2, k / 2})
                                                       .bias(!config_.batch_norm)));
      layer.conv = nn::AnyModule(conv);
      if (config_.batch_norm)
        layer.norm = nn::AnyModule(register_module(name + "_norm", nn::BatchNorm3d(spec.channels)));
    }
    if (spec.kind != LayerKind::maxpool2d) in_channels = spec.channels;
    layers_.push_back(std::move(layer));
  }
  std::int64_t features = shapes.back().elements();
  for (std::size_t i = 0; i < config_.hidden.size(); ++i) {
    hidden_.push_back(register_module(fmt::format("hidden{}", i), nn::Linear(features, config_.hidden[i])));
    features = config_.hidden[i];
  }
  dropout_ = register_module("dropout", nn::Dropout(config_.dropout));
  output_ = register_module("output",
                            nn::Linear(features, static_cast<std::int64_t>(future_step_count * data::action_count)));
}

torch::Tensor ActionNetImpl::forward(const torch::Tensor& input) {
  // A conv2d sees the frames as a batch of images, [B, T, C, H, W] (frame-major); a conv3d needs [B, C, T, H, W]
  // (channel-major). The layout changes, one copy, only where the kind of convolution changes: max pooling works
  // on either, as it pools every leading index alike. The flattened features are frame-major, as the hidden
  // layer's weights expect.
  torch::Tensor x = input;
  const std::int64_t batch = x.size(0);
  bool frame_major = true;
  const auto swap_frames_and_channels = [&x, &frame_major] {
    x = x.permute({0, 2, 1, 3, 4}).contiguous();
    frame_major = !frame_major;
  };
  for (Layer& layer : layers_) {
    if (layer.kind == LayerKind::maxpool2d) {
      const std::int64_t dim1 = x.size(1);
      const std::int64_t dim2 = x.size(2);
      torch::Tensor pooled = torch::max_pool2d(x.reshape({batch * dim1 * dim2, 1, x.size(3), x.size(4)}), 2);
      x = pooled.reshape({batch, dim1, dim2, pooled.size(2), pooled.size(3)});
      continue;
    }
    if (layer.kind == LayerKind::conv3d) {
      if (frame_major) swap_frames_and_channels();
      x = layer.conv.forward(x);
      if (!layer.norm.is_empty()) x = layer.norm.forward(x);
      x = torch::relu_(x);  // in place: neither batch norm nor convolution keeps its output for the backward pass
      continue;
    }
    if (!frame_major) swap_frames_and_channels();
    const std::int64_t time = x.size(1);
    torch::Tensor frames = layer.conv.forward(x.reshape({batch * time, x.size(2), x.size(3), x.size(4)}));
    if (!layer.norm.is_empty()) frames = layer.norm.forward(frames);
    frames = torch::relu_(frames);
    x = frames.reshape({batch, time, frames.size(1), frames.size(2), frames.size(3)});
  }
  if (!frame_major) swap_frames_and_channels();
  x = x.reshape({batch, -1});
  for (nn::Linear& layer : hidden_) x = dropout_(torch::relu(layer(x)));
  return output_(x).reshape(
      {batch, static_cast<std::int64_t>(future_step_count), static_cast<std::int64_t>(data::action_count)});
}

std::int64_t ActionNetImpl::parameter_count() const {
  std::int64_t count = 0;
  for (const torch::Tensor& p : parameters()) count += p.numel();
  return count;
}

}  // namespace actseq::predictor
