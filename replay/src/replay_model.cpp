// The network behind the replay's BatchPredictor (the only replay source that includes LibTorch).
#include "actseq/replay/replay_model.hpp"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cstring>

#include "actseq/core/error.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/model_files.hpp"

namespace actseq::replay {

namespace {

class NetworkPredictor final : public BatchPredictor {
 public:
  NetworkPredictor(const predictor::ModelConfig& config, const std::filesystem::path& weights)
      : config_(config), spec_(config.raster_spec()), net_(config) {
    predictor::load_weights(net_, weights);
    net_->eval();
  }

  const predictor::RasterSpec& raster_spec() const override { return spec_; }

  std::vector<float> predict(std::span<const float> rasters, std::size_t n) override {
    if (rasters.size() != n * spec_.floats_per_sample())
      throw Error(fmt::format("replay network: {} floats for {} samples", rasters.size(), n));
    torch::NoGradGuard no_grad;
    const std::int64_t r = config_.resolution_px;
    // from_blob does not copy; the span outlives the call and the network does not write its input.
    const torch::Tensor input =
        torch::from_blob(const_cast<float*>(rasters.data()),  // NOLINT: read only (from_blob takes a non-const pointer)
                         {static_cast<std::int64_t>(n), static_cast<std::int64_t>(predictor::raster_frame_count),
                          static_cast<std::int64_t>(predictor::raster_channels_per_frame), r, r},
                         torch::kFloat32);
    const torch::Tensor probabilities = torch::softmax(net_->forward(input), -1).contiguous();
    std::vector<float> out(static_cast<std::size_t>(probabilities.numel()));
    std::memcpy(out.data(), probabilities.data_ptr<float>(), out.size() * sizeof(float));
    return out;
  }

 private:
  predictor::ModelConfig config_;
  predictor::RasterSpec spec_;
  predictor::ActionNet net_;
};

}  // namespace

std::unique_ptr<BatchPredictor> load_replay_network(const std::filesystem::path& model_dir, unsigned threads) {
  const predictor::ModelConfig config = predictor::read_model_config(model_dir / "config.json");
  if (!std::filesystem::is_regular_file(model_dir / "weights.pt"))
    throw InputError((model_dir / "weights.pt").string(), std::nullopt,
                     "no weights: train the model first (actseq train)");
  torch::set_num_threads(static_cast<int>(threads));
  return std::make_unique<NetworkPredictor>(config, model_dir / "weights.pt");
}

std::string replay_network_name(const std::filesystem::path& model_dir) {
  return predictor::read_model_config(model_dir / "config.json").name;
}

}  // namespace actseq::replay
