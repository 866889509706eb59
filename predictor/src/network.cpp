#include "actseq/predictor/network.hpp"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cstring>
#include <filesystem>
#include <optional>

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
  std::optional<Calibration> calibration;
  std::string calibration_note;
  // The network's logits of n samples, [n, 30, 5].
  torch::Tensor forward(std::span<const float> rasters, std::size_t n);
};

Network Network::load(const std::filesystem::path& model_dir, unsigned threads, CalibrationUse calibration) {
  const ModelFolder folder(model_dir);
  // The folder's files against model.json's hashes (all but the calibration a refit replaces).
  const ModelConfig config =
      folder.open(calibration == CalibrationUse::refit ? FolderCheck::model_files : FolderCheck::every_file);
  torch::set_num_threads(static_cast<int>(threads));
  auto loaded = std::make_unique<Loaded>(config);
  load_weights(loaded->net, folder.weights_file());
  loaded->net->eval();
  if (calibration == CalibrationUse::apply) {
    if (std::filesystem::exists(folder.calibration_file())) {
      loaded->calibration = read_calibration(folder.calibration_file()).calibration;
    } else {
      loaded->calibration_note =
          fmt::format("{} has no calibration.json: its probabilities are uncalibrated (actseq calibrate fits one)",
                      model_dir.string());
    }
  }
  return Network(std::move(loaded));
}

Network::Network(std::unique_ptr<Loaded> loaded) : loaded_(std::move(loaded)) {}
Network::Network(Network&&) noexcept = default;
Network& Network::operator=(Network&&) noexcept = default;
Network::~Network() = default;

const ModelConfig& Network::config() const { return loaded_->config; }
const RasterSpec& Network::raster_spec() const { return loaded_->spec; }
std::string Network::name() const { return loaded_->config.name + (loaded_->calibration ? "+calibration" : ""); }
const std::optional<Calibration>& Network::calibration() const { return loaded_->calibration; }
const std::string& Network::calibration_note() const { return loaded_->calibration_note; }

torch::Tensor Network::Loaded::forward(std::span<const float> rasters, std::size_t n) {
  if (rasters.size() != n * spec.floats_per_sample())
    throw InternalError(
        fmt::format("network: {} floats for {} samples of {}", rasters.size(), n, spec.floats_per_sample()));
  const std::int64_t r = config.resolution_px;
  // from_blob does not copy; the span outlives the call and the network does not write its input.
  const torch::Tensor input =
      torch::from_blob(const_cast<float*>(rasters.data()),  // NOLINT: read only (from_blob takes a non-const pointer)
                       {static_cast<std::int64_t>(n), static_cast<std::int64_t>(raster_frame_count),
                        static_cast<std::int64_t>(spec.channels_per_frame()), r, r},
                       torch::kFloat32);
  return net->forward(input);
}

namespace {

std::vector<float> to_vector(const torch::Tensor& tensor) {
  const torch::Tensor values = tensor.contiguous();
  std::vector<float> out(static_cast<std::size_t>(values.numel()));
  std::memcpy(out.data(), values.data_ptr<float>(), out.size() * sizeof(float));
  return out;
}

}  // namespace

std::vector<float> Network::predict(std::span<const float> rasters, std::size_t n) {
  torch::NoGradGuard no_grad;
  const torch::Tensor logits = loaded_->forward(rasters, n);
  if (!loaded_->calibration) return to_vector(torch::softmax(logits, -1));  // the bytes of an uncalibrated model
  std::vector<float> out = to_vector(logits);
  calibrated_probabilities(*loaded_->calibration, out, out);  // row by row: each row is read before it is written
  return out;
}

std::vector<float> Network::logits(std::span<const float> rasters, std::size_t n) {
  torch::NoGradGuard no_grad;
  return to_vector(loaded_->forward(rasters, n));
}

}  // namespace actseq::predictor
