#include "actseq/predictor/network.hpp"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cstring>

#include "actseq/core/error.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_files.hpp"
#include "actseq/predictor/model_folder.hpp"

namespace actseq::predictor {

struct Network::Loaded {
  explicit Loaded(const ModelConfig& c) : config(c), spec(c.raster_spec()), net(c) {}
  ModelConfig config;
  RasterSpec spec;
  ActionNet net;
};

Network Network::load(const std::filesystem::path& model_dir, unsigned threads) {
  const ModelFolder folder(model_dir);
  const ModelConfig config = folder.open();
  torch::set_num_threads(static_cast<int>(threads));
  auto loaded = std::make_unique<Loaded>(config);
  load_weights(loaded->net, folder.weights_file());
  loaded->net->eval();
  return Network(std::move(loaded));
}

Network::Network(std::unique_ptr<Loaded> loaded) : loaded_(std::move(loaded)) {}
Network::Network(Network&&) noexcept = default;
Network& Network::operator=(Network&&) noexcept = default;
Network::~Network() = default;

const ModelConfig& Network::config() const { return loaded_->config; }
const RasterSpec& Network::raster_spec() const { return loaded_->spec; }
std::string Network::name() const { return loaded_->config.name; }

std::vector<float> Network::predict(std::span<const float> rasters, std::size_t n) {
  if (rasters.size() != n * loaded_->spec.floats_per_sample())
    throw InternalError(
        fmt::format("network: {} floats for {} samples of {}", rasters.size(), n, loaded_->spec.floats_per_sample()));
  torch::NoGradGuard no_grad;
  const std::int64_t r = loaded_->config.resolution_px;
  // from_blob does not copy; the span outlives the call and the network does not write its input.
  const torch::Tensor input =
      torch::from_blob(const_cast<float*>(rasters.data()),  // NOLINT: read only (from_blob takes a non-const pointer)
                       {static_cast<std::int64_t>(n), static_cast<std::int64_t>(raster_frame_count),
                        static_cast<std::int64_t>(loaded_->spec.channels_per_frame()), r, r},
                       torch::kFloat32);
  const torch::Tensor probabilities = torch::softmax(loaded_->net->forward(input), -1).contiguous();
  std::vector<float> out(static_cast<std::size_t>(probabilities.numel()));
  std::memcpy(out.data(), probabilities.data_ptr<float>(), out.size() * sizeof(float));
  return out;
}

}  // namespace actseq::predictor
