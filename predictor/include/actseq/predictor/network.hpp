// A trained network as the one inference path: predict, eval --model and the replay load a model folder into a
// Network and call predict on rasters. LibTorch stays in network.cpp (this header is plain C++).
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
  static Network load(const std::filesystem::path& model_dir, unsigned threads,
                      CalibrationUse calibration = CalibrationUse::apply);

  Network(Network&&) noexcept;
  Network& operator=(Network&&) noexcept;
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;
  ~Network() override;

  const ModelConfig& config() const;
  const RasterSpec& raster_spec() const override;
  // The config's name, with "+calibration" when predict applies one ("cpu+calibration"): what reports and the
  // predictions file's source call the model.
  std::string name() const override;
  // The calibration predict applies; nullopt: the plain softmax (CalibrationUse::off, or no calibration.json).
  const std::optional<Calibration>& calibration() const;
  // One line for the user when the folder has no calibration.json to apply; empty otherwise.
  const std::string& calibration_note() const;
  // Per step, no augmentation: n x 30 x 5 floats, softmax(z / T + b) with the calibration, softmax(z) without.
  std::vector<float> predict(std::span<const float> rasters, std::size_t n) override;
  // The network's raw outputs z, n x 30 x 5 floats (what a calibration is fitted on).
  std::vector<float> logits(std::span<const float> rasters, std::size_t n);

 private:
  struct Loaded;  // the config and the LibTorch module
  explicit Network(std::unique_ptr<Loaded> loaded);
  std::unique_ptr<Loaded> loaded_;
};

}  // namespace actseq::predictor
