// A TorchScript model folder (torchscript.json + torchscript.pt, hashed in model.json) through Network::load, the one
// inference path of predict, eval --model, calibrate and replay: its probabilities (logits or probabilities
// contract, with and without calibration.json), and the one-line refusals at load of a model whose input or output
// shape does not match its torchscript.json, of a file that is no TorchScript, and of a mixed-up folder. The models
// are written in TorchScript's language from C++ (torch::jit::Module::define), so no Python is needed here.
#include <gtest/gtest.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/predictor/calibration.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/predictor/torchscript_spec.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "actseq/test/tiny_model.hpp"

namespace actseq::predictor {
namespace {

namespace fs = std::filesystem;

constexpr int kResolution = 16;
const std::string kPaperLayers = R"(["lanes", "target", "target vx", "target vy", "others", "others vx", "others vy"])";
const std::string kAllLayers =
    R"(["lanes", "target", "target vx", "target vy", "others", "others vx", "others vy", "lane direction x",
        "lane direction y", "turn left", "turn straight", "turn right", "lane change", "traffic light"])";

std::string spec_text(const std::string& layers, const std::string& output = "logits") {
  return R"({"name": "linear", "input": {"resolution_px": 16, "extent_m": 50, "frames": [0, 4, 9, 14, 19],
             "layers": )" +
         layers + R"(}, "output": ")" + output + "\"}";
}

// A linear model of 7-layer 16 px rasters: logits = flatten(x) @ w, [B, 30, 5]; `returns` is its last line, so a
// test can break its output contract.
torch::jit::Module linear_model(const torch::Tensor& w, const std::string& returns = "z.reshape(b, 30, 5)") {
  torch::jit::Module m("Linear");
  m.register_parameter("w", w, false);
  m.define(
      "def forward(self, x):\n"
      "    b = x.size(0)\n"
      "    z = torch.matmul(x.reshape(b, -1), self.w)\n"
      "    return " +
      returns + "\n");
  return m;
}

torch::Tensor weights(std::uint64_t seed) {
  torch::manual_seed(seed);
  return torch::randn({5 * 7 * kResolution * kResolution, 150}) * 0.05;
}

// The folder as an exporter leaves it: the model, its spec, model.json with their hashes last.
void write_folder(const ModelFolder& folder, torch::jit::Module& model, const std::string& spec) {
  fs::create_directories(folder.root());
  model.save(folder.torchscript_file().string());
  write_file_atomically(folder.torchscript_spec_file(), spec);
  folder.write_record(R"({"exported_from": "a test"})");
}

std::vector<float> random_rasters(std::size_t n, std::uint64_t seed) {
  torch::manual_seed(seed);
  const torch::Tensor x = torch::rand({static_cast<std::int64_t>(n), 5, 7, kResolution, kResolution});
  return {x.data_ptr<float>(), x.data_ptr<float>() + x.numel()};
}

torch::Tensor as_input(const std::vector<float>& rasters, std::size_t n) {
  return torch::from_blob(const_cast<float*>(rasters.data()),  // NOLINT: read only
                          {static_cast<std::int64_t>(n), 5, 7, kResolution, kResolution}, torch::kFloat32)
      .clone();
}

float max_difference(const std::vector<float>& a, const torch::Tensor& b) {
  const torch::Tensor expected = b.contiguous();
  EXPECT_EQ(a.size(), static_cast<std::size_t>(expected.numel()));
  float worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - expected.data_ptr<float>()[i]));
  return worst;
}

// The one-line InputError (exit 3) that loading `folder` gives.
std::string refusal(const ModelFolder& folder) {
  try {
    Network::load(folder.root(), 1);
  } catch (const InputError& e) {
    EXPECT_EQ(e.exit_code(), 3);
    std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
    return what;
  }
  ADD_FAILURE() << "loaded " << folder.root();
  return {};
}

bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

TEST(TorchScriptModel, PredictsTheSoftmaxOfItsLogitsAsTheOwnNetworkDoes) {
  test::ScratchDir dir("ts_logits");
  const ModelFolder folder(dir.path());
  torch::jit::Module model = linear_model(weights(1));
  write_folder(folder, model, spec_text(kPaperLayers));

  Network network = Network::load(dir.path(), 1);
  EXPECT_EQ(network.name(), "linear");
  EXPECT_FALSE(network.config().has_value());
  EXPECT_NE(network.calibration_note().find("has no calibration.json"), std::string::npos);
  EXPECT_EQ(network.raster_spec().floats_per_sample(), 5U * 7 * kResolution * kResolution);
  const std::vector<float> rasters = random_rasters(3, 2);
  const torch::Tensor logits = torch::matmul(as_input(rasters, 3).reshape({3, -1}), weights(1)).reshape({3, 30, 5});
  EXPECT_LT(max_difference(network.predict(rasters, 3), torch::softmax(logits, -1)), 1e-6F);
  EXPECT_LT(max_difference(network.logits(rasters, 3), logits), 1e-5F);
}

TEST(TorchScriptModel, ProbabilitiesAreTakenAsGivenAndCalibratedThroughTheirLogarithms) {
  test::ScratchDir dir("ts_probabilities");
  const ModelFolder folder(dir.path());
  torch::jit::Module model = linear_model(weights(3), "torch.softmax(z.reshape(b, 30, 5), -1)");
  write_folder(folder, model, spec_text(kPaperLayers, "probabilities"));
  const std::vector<float> rasters = random_rasters(2, 4);
  const torch::Tensor p =
      torch::softmax(torch::matmul(as_input(rasters, 2).reshape({2, -1}), weights(3)).reshape({2, 30, 5}), -1);
  EXPECT_LT(max_difference(Network::load(dir.path(), 1).predict(rasters, 2), p), 1e-6F);

  CalibrationRecord calibration;
  calibration.calibration.temperature = 2.0;
  calibration.calibration.bias = {0.4, 0, 0, -0.4, 0};
  write_file_atomically(folder.calibration_file(), format_calibration(calibration));
  folder.record_hashes();
  Network calibrated = Network::load(dir.path(), 1);
  EXPECT_EQ(calibrated.name(), "linear+calibration");
  const torch::Tensor bias = torch::tensor({0.4F, 0.F, 0.F, -0.4F, 0.F});
  EXPECT_LT(max_difference(calibrated.predict(rasters, 2), torch::softmax(p.log() / 2.0 + bias, -1)), 1e-5F);
  EXPECT_LT(max_difference(Network::load(dir.path(), 1, CalibrationUse::off).predict(rasters, 2), p), 1e-6F);
}

TEST(TorchScriptModel, AModelMadeForOtherInputLayersIsRefusedAtLoadWithOneLine) {
  test::ScratchDir dir("ts_layers");
  const ModelFolder folder(dir.path());
  torch::jit::Module model = linear_model(weights(5));  // reads 7 layers; the spec promises 14
  write_folder(folder, model, spec_text(kAllLayers));
  const std::string what = refusal(folder);
  EXPECT_TRUE(starts_with(what, folder.torchscript_file().string() +
                                    ": forward does not take the input torchscript.json describes, a float32 tensor "
                                    "[2, 5, 14, 16, 16] (batch, frames, layers, rows, columns): "))
      << what;
}

TEST(TorchScriptModel, AnOutputOtherThanThirtyStepsOfFiveClassesIsRefusedAtLoad) {
  test::ScratchDir dir("ts_output");
  const struct {
    std::string returns;
    std::string spec_output;
    std::string message;
  } cases[] = {
      {"z", "logits",
       "forward returned a tensor [2, 150] for 2 samples; torchscript.json's output contract is "
       "[2, 30, 5] (batch, 30 future steps, classes c tl tr ll lr)"},
      {"z.reshape(b, 50, 3)", "logits", "forward returned a tensor [2, 50, 3] for 2 samples"},
      {"z.reshape(b, 30, 5).long()", "logits", "forward returned Long values"},
      {"z.reshape(b, 30, 5) / 0.0", "logits", "forward returned a non-finite value for 2 samples"},
      {"(z.reshape(b, 30, 5), z)", "logits", "forward returned a Tuple, not a tensor [batch, 30, 5]"},
      {"z.reshape(b, 30, 5) + 1.0", "probabilities",
       "torchscript.json says \"output\": \"probabilities\", but a step of the output is not a distribution"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const ModelFolder folder(dir / std::to_string(i++));
    torch::jit::Module model = linear_model(weights(6), c.returns);
    write_folder(folder, model, spec_text(kPaperLayers, c.spec_output));
    const std::string what = refusal(folder);
    EXPECT_TRUE(starts_with(what, folder.torchscript_file().string() + ": " + c.message)) << c.returns << ": " << what;
  }
}

TEST(TorchScriptModel, AFileThatIsNoTorchScriptIsRefusedWithOneLine) {
  test::ScratchDir dir("ts_damaged");
  torch::jit::Module model = linear_model(weights(7));
  const ModelFolder good(dir / "good");
  write_folder(good, model, spec_text(kPaperLayers));
  const std::string bytes = read_file(good.torchscript_file());
  for (const std::string& content :
       {std::string("this is not a TorchScript file\n"), bytes.substr(0, bytes.size() / 2)}) {
    const ModelFolder folder(dir / std::to_string(content.size()));
    fs::create_directories(folder.root());
    write_file_atomically(folder.torchscript_file(), content);  // hashed as it is: the file itself is wrong
    write_file_atomically(folder.torchscript_spec_file(), spec_text(kPaperLayers));
    folder.write_record("{}");
    const std::string what = refusal(folder);
    // The tensor-record check (tensor_archive.hpp) refuses both before torch::jit::load reads them.
    EXPECT_EQ(what, folder.torchscript_file().string() +
                        ": not a TorchScript file (truncated or damaged: no zip directory at its end)");
  }
}

TEST(TorchScriptModel, TheFolderRulesOfTheOwnNetworkHoldForItsFiles) {
  test::ScratchDir dir("ts_folder");
  const ModelFolder folder(dir.path());
  torch::jit::Module model = linear_model(weights(8));
  write_folder(folder, model, spec_text(kPaperLayers));
  EXPECT_EQ(folder.format(), ModelFormat::torchscript);
  EXPECT_THROW(folder.open(), InputError);  // the own network's reader names torchscript.json
  EXPECT_THROW(folder.check_training_start(false, parse_model_config(test::tiny_model_config(), "tiny")), ConfigError);

  torch::jit::Module other = linear_model(weights(9));  // another model copied in after model.json was written
  other.save(folder.torchscript_file().string());
  EXPECT_NE(refusal(folder).find(folder.torchscript_file().string() + ": content hash fnv1a64:"), std::string::npos);
  folder.record_hashes();
  EXPECT_NO_THROW(Network::load(folder.root(), 1));

  write_file_atomically(folder.torchscript_spec_file(), spec_text(kPaperLayers, "logit"));
  folder.record_hashes();
  EXPECT_NE(refusal(folder).find("torchscript.json: output: expected \"logits\" or \"probabilities\""),
            std::string::npos);

  write_file_atomically(folder.config_file(), test::tiny_model_config());
  EXPECT_NE(refusal(folder).find("holds both config.json (actseq's network) and torchscript.json"), std::string::npos);
}

}  // namespace
}  // namespace actseq::predictor
