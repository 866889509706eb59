// A trained network as the one inference path: predict, eval --model, calibrate and the replay load a model folder
// into a Network and call predict on rasters. The folder holds actseq's own network or a TorchScript model
// (model_folder.hpp, torchscript_spec.hpp); both are used alike. LibTorch stays in network.cpp (this header is plain
// C++).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "actseq/predictor/batch_predictor.hpp"
#include "actseq/predictor/calibration.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/raster.hpp"

namespace actseq::predictor {

// Whether predict applies the folder's calibration.json (the default) or gives the network's plain softmax
// (--no-calibration: the bytes of a model without calibration; the file is still checked against model.json), or
// neither reads nor checks it (refit: actseq calibrate, which replaces it).
enum class CalibrationUse : std::uint8_t { apply, off, refit };

class Network final : public BatchPredictor {
 public:
  // The network of a trained model folder (model_folder.hpp: config.json, weights.pt and calibration.json, checked
  // against model.json's hashes; InputError naming the file when one is missing, damaged, not the recorded one or of
  // another configuration), in eval mode. `threads`: LibTorch's thread count, which is process-wide.
  // A TorchScript folder (torchscript.json, torchscript.pt): the same hash checks, then torch::jit::load and one
  // forward of two all-zero rasters of the spec's shape; InputError naming torchscript.pt when it is no TorchScript
  // file, when its forward refuses that input (a model made for other layers or another resolution), or when the
  // output is not [2, 30, 5] finite values (for "probabilities": each step non-negative and summing to 1 within 1e-3).
  // Its calibration.json, when there is one, is applied as the own network's (to the log-probabilities of a
  // "probabilities" model).
  static Network load(const std::filesystem::path& model_dir, unsigned threads,
                      CalibrationUse calibration = CalibrationUse::apply);

  Network(Network&&) noexcept;
  Network& operator=(Network&&) noexcept;
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;
  ~Network() override;

  // actseq's network's configuration; nullopt for a TorchScript model.
  const std::optional<ModelConfig>& config() const;
  const RasterSpec& raster_spec() const override;
  // The config's name (a TorchScript model's: torchscript.json's), with "+calibration" when predict applies one
  // ("cpu+calibration"): what reports and the predictions file's source call the model.
  std::string name() const override;
  // The calibration predict applies; nullopt: the plain softmax (CalibrationUse::off, or no calibration.json).
  const std::optional<Calibration>& calibration() const;
  // One line for the user when the folder has no calibration.json to apply; empty otherwise.
  const std::string& calibration_note() const;
  // Per step, no augmentation: n x 30 x 5 floats, softmax(z / T + b) with the calibration, softmax(z) without.
  std::vector<float> predict(std::span<const float> rasters, std::size_t n) override;
  // The network's raw outputs z, n x 30 x 5 floats (what a calibration is fitted on); for a TorchScript model that
  // outputs probabilities, their logarithms (each at least log 1e-30, so they stay finite).
  std::vector<float> logits(std::span<const float> rasters, std::size_t n);

 private:
  struct Loaded;  // the config or the TorchScript spec, and the LibTorch module
  explicit Network(std::unique_ptr<Loaded> loaded);
  std::unique_ptr<Loaded> loaded_;
};

}  // namespace actseq::predictor
