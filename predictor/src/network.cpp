#include "actseq/predictor/network.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <sstream>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_files.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/tensor_archive.hpp"

namespace actseq::predictor {

// A TorchScript model and what it was checked against at load.
struct ScriptedModel {
  torch::jit::Module module;
  ModelOutput output = ModelOutput::logits;
  std::filesystem::path file;  // torchscript.pt, for messages
};

struct Network::Loaded {
  explicit Loaded(const ModelConfig& c) : config(c), spec(c.raster_spec()), name(c.name), net(c) {}
  Loaded(const TorchScriptSpec& s, ScriptedModel m) : spec(s.raster), name(s.name), script(std::move(m)) {}
  std::optional<ModelConfig> config;  // actseq's network; nullopt for a TorchScript model
  RasterSpec spec;
  std::string name;
  ActionNet net{nullptr};
  std::optional<ScriptedModel> script;
  std::optional<Calibration> calibration;
  std::string calibration_note;
  // The model's raw output of n samples, [n, 30, 5]: logits, or a TorchScript model's probabilities.
  torch::Tensor forward(std::span<const float> rasters, std::size_t n);
  bool outputs_probabilities() const { return script && script->output == ModelOutput::probabilities; }
};

namespace {

// The line of a LibTorch or TorchScript message that says what went wrong: the last non-empty one without the C++
// backtrace (TorchScript's interpreter puts its traceback first and the Python-style error last).
std::string torch_message(const std::exception& error) {
  const auto* c10_error = dynamic_cast<const c10::Error*>(&error);
  const std::string what = c10_error != nullptr ? c10_error->what_without_backtrace() : error.what();
  std::string line;
  std::size_t start = 0;
  while (start < what.size()) {
    const std::size_t end = std::min(what.find('\n', start), what.size());
    const std::string candidate = what.substr(start, end - start);
    if (candidate.find_first_not_of(" \t") != std::string::npos) line = candidate;
    start = end + 1;
  }
  return line.substr(line.find_first_not_of(" \t") == std::string::npos ? 0 : line.find_first_not_of(" \t"));
}

std::string shape_text(c10::IntArrayRef sizes) { return fmt::format("[{}]", fmt::join(sizes, ", ")); }

// Rasters as the model's input tensor [n, 5, layers, H, W]; from_blob does not copy (the span outlives the call and
// no model writes its input).
torch::Tensor input_tensor(const RasterSpec& spec, std::span<const float> rasters, std::size_t n) {
  if (rasters.size() != n * spec.floats_per_sample())
    throw InternalError(
        fmt::format("network: {} floats for {} samples of {}", rasters.size(), n, spec.floats_per_sample()));
  const std::int64_t r = spec.resolution_px;
  return torch::from_blob(
      const_cast<float*>(rasters.data()),  // NOLINT: read only (from_blob takes a non-const pointer)
      {static_cast<std::int64_t>(n), static_cast<std::int64_t>(raster_frame_count),
       static_cast<std::int64_t>(spec.channels_per_frame()), r, r},
      torch::kFloat32);
}

// A TorchScript model's output for n samples held to the contract of torchscript.json: [n, 30, 5] finite float
// values, and for probabilities each step non-negative, summing to 1 within 1e-3. InputError naming the file.
torch::Tensor checked_output(const torch::jit::IValue& value, const ScriptedModel& model, std::size_t n) {
  const std::string file = model.file.string();
  if (!value.isTensor())
    throw InputError(file, std::nullopt,
                     fmt::format("forward returned a {}, not a tensor [batch, 30, 5]", value.tagKind()));
  const torch::Tensor output = value.toTensor();
  const std::vector<std::int64_t> expected = {static_cast<std::int64_t>(n),
                                              static_cast<std::int64_t>(future_step_count),
                                              static_cast<std::int64_t>(data::action_count)};
  if (!output.sizes().equals(expected))
    throw InputError(file, std::nullopt,
                     fmt::format("forward returned a tensor {} for {} samples; torchscript.json's output contract is "
                                 "{} (batch, 30 future steps, classes c tl tr ll lr)",
                                 shape_text(output.sizes()), n, shape_text(expected)));
  if (!output.is_floating_point())
    throw InputError(file, std::nullopt,
                     fmt::format("forward returned {} values; the output contract is floating point",
                                 c10::toString(output.scalar_type())));
  const torch::Tensor values = output.to(torch::kFloat32).contiguous();
  if (!torch::isfinite(values).all().item<bool>())
    throw InputError(file, std::nullopt, fmt::format("forward returned a non-finite value for {} samples", n));
  if (model.output == ModelOutput::probabilities) {
    const bool distributions =
        (values >= 0).all().item<bool>() && ((values.sum(-1) - 1).abs() <= 1e-3).all().item<bool>();
    if (!distributions)
      throw InputError(file, std::nullopt,
                       "torchscript.json says \"output\": \"probabilities\", but a step of the output is not a "
                       "distribution (negative, or not summing to 1); \"logits\" if the model gives logits");
  }
  return values;
}

// torch::jit::load of the folder's model, then one forward of two all-zero rasters, so a model that cannot read
// the specified input or does not give the contracted output is refused here with one line, before any data is read.
ScriptedModel load_scripted(const ModelFolder& folder, const TorchScriptSpec& spec) {
  ScriptedModel model{torch::jit::Module(), spec.output, folder.torchscript_file()};
  const std::string file = model.file.string();
  // The bytes checked are the bytes loaded: torch::jit::load trusts the sizes the pickles state and reads past a
  // short tensor record (garbage weights or SIGSEGV), so the records are checked first.
  const std::string bytes = read_file(model.file);
  check_tensor_archive(bytes, file, kTorchScriptFile);
  try {
    std::istringstream stream(bytes);
    model.module = torch::jit::load(stream);
  } catch (const std::exception& e) {
    throw InputError(file, std::nullopt,
                     fmt::format("not a TorchScript file (torch.jit.save writes one): {}", torch_message(e)));
  }
  model.module.eval();
  constexpr std::size_t kProbe = 2;
  const std::vector<float> zeros(kProbe * spec.raster.floats_per_sample(), 0.0F);
  const torch::Tensor input = input_tensor(spec.raster, zeros, kProbe);
  torch::jit::IValue output;
  try {
    torch::NoGradGuard no_grad;
    output = model.module.forward({input});
  } catch (const std::exception& e) {
    throw InputError(file, std::nullopt,
                     fmt::format("forward does not take the input torchscript.json describes, a float32 tensor {} "
                                 "(batch, frames, layers, rows, columns): {}",
                                 shape_text(input.sizes()), torch_message(e)));
  }
  checked_output(output, model, kProbe);
  return model;
}

}  // namespace

Network Network::load(const std::filesystem::path& model_dir, unsigned threads, CalibrationUse calibration) {
  const ModelFolder folder(model_dir);
  // The folder's files against model.json's hashes (all but the calibration a refit replaces).
  const FolderCheck check = calibration == CalibrationUse::refit ? FolderCheck::model_files : FolderCheck::every_file;
  torch::set_num_threads(static_cast<int>(threads));
  std::unique_ptr<Loaded> loaded;
  if (folder.format() == ModelFormat::torchscript) {
    const TorchScriptSpec spec = folder.open_torchscript(check);
    loaded = std::make_unique<Loaded>(spec, load_scripted(folder, spec));
  } else {
    loaded = std::make_unique<Loaded>(folder.open(check));
    load_weights(loaded->net, folder.weights_file());
    loaded->net->eval();
  }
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

const std::optional<ModelConfig>& Network::config() const { return loaded_->config; }
const RasterSpec& Network::raster_spec() const { return loaded_->spec; }
std::string Network::name() const { return loaded_->name + (loaded_->calibration ? "+calibration" : ""); }
const std::optional<Calibration>& Network::calibration() const { return loaded_->calibration; }
const std::string& Network::calibration_note() const { return loaded_->calibration_note; }

torch::Tensor Network::Loaded::forward(std::span<const float> rasters, std::size_t n) {
  const torch::Tensor input = input_tensor(spec, rasters, n);
  if (!script) return net->forward(input);
  return checked_output(script->module.forward({input}), *script, n);
}

namespace {

std::vector<float> to_vector(const torch::Tensor& tensor) {
  const torch::Tensor values = tensor.contiguous();
  std::vector<float> out(static_cast<std::size_t>(values.numel()));
  std::memcpy(out.data(), values.data_ptr<float>(), out.size() * sizeof(float));
  return out;
}

// The smallest probability whose logarithm a calibration sees: log 1e-30 = -69 keeps the fit finite.
constexpr double kSmallestProbability = 1e-30;

}  // namespace

std::vector<float> Network::predict(std::span<const float> rasters, std::size_t n) {
  torch::NoGradGuard no_grad;
  const torch::Tensor output = loaded_->forward(rasters, n);
  if (!loaded_->calibration) {
    if (loaded_->outputs_probabilities()) return to_vector(output);  // the model's own probabilities
    return to_vector(torch::softmax(output, -1));                    // the bytes of an uncalibrated model
  }
  std::vector<float> out =
      to_vector(loaded_->outputs_probabilities() ? output.clamp_min(kSmallestProbability).log() : output);
  calibrated_probabilities(*loaded_->calibration, out, out);  // row by row: each row is read before it is written
  return out;
}

std::vector<float> Network::logits(std::span<const float> rasters, std::size_t n) {
  torch::NoGradGuard no_grad;
  const torch::Tensor output = loaded_->forward(rasters, n);
  return to_vector(loaded_->outputs_probabilities() ? output.clamp_min(kSmallestProbability).log() : output);
}

}  // namespace actseq::predictor
