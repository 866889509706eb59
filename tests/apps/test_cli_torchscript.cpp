// Bring your own predictor (issue #22) through the built binaries: a tiny network trained by `actseq train`, exported
// to a TorchScript model folder by scripts/export_torchscript.py (Debian's python3 and torch), gives the same
// probabilities within 1e-5 as the network it came from in `actseq predict` (calibrated and not), scores in
// `actseq eval --model`, is recalibrated by `actseq calibrate` and runs in a short `actseq replay --model`; a folder
// whose torchscript.pt is no TorchScript, is a damaged archive (a tensor record cut short, the file cut in half) or
// whose torchscript.json promises other input layers is refused with one line (exit 3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "actseq/data/shard.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/predictor/predictions.hpp"
#include "actseq/predictor/tensor_archive.hpp"
#include "actseq/test/map_builders.hpp"
#include "actseq/test/prediction_samples.hpp"
#include "actseq/test/tiny_model.hpp"
#include "actseq/test/zip_writer.hpp"
#include "cli_runner.hpp"

namespace actseq::test {
namespace {

namespace fs = std::filesystem;
using data::Action;

// The tests' tiny network (actseq/test/tiny_model.hpp), trained on these 16 samples in about a second.
const std::string kTinyConfig = tiny_model_config(
    R"({"batch_size": 8, "epochs": 1, "epoch_samples": 16, "learning_rate": 0.001, "loader_workers": 1})");

// One model trained and exported for every test of the suite (the work of a few seconds, done once).
class CliTorchScript : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("cli_torchscript");
    // Cars on the corridor's lanes (map_builders.hpp), every third changing lane to the left.
    std::vector<data::Sample> train, val, test;
    for (int i = 0; i < 16; ++i) {
      const bool changes = i % 3 == 0;
      data::Sample s =
          moving_target(i, 20.0 + 9.0 * i, 3.5 * (i % 2), 8.0 + i % 4, changes ? 1.5 : 0.0,
                        changes ? future_with(Action::change_left, 5, 20) : future_with(Action::cruise, 0, 0));
      s.scene = i < 8 ? "train" : i < 12 ? "val" : "test";  // splits must not share scenes
      (i < 8 ? train : i < 12 ? val : test).push_back(std::move(s));
    }
    write_prediction_dataset(*dir_ / "corridor", {{"train", train}, {"val", val}, {"test", test}},
                             map::format_argoverse1_xml(three_lane_corridor()));
    std::ofstream(*dir_ / "tiny.json") << kTinyConfig;
    trained_ =
        run_actseq("train " + data() + " --config " + at("tiny.json") + " --out " + at("model") + " --threads 1");
    exported_ = run_python("'" + std::string(ACTSEQ_SOURCE_DIR) + "/scripts/export_torchscript.py' --model " +
                           at("model") + " --out " + at("ts"));
  }
  static void TearDownTestSuite() { delete dir_; }
  void SetUp() override {
    ASSERT_EQ(trained_.exit_code, 0) << trained_.err;
    ASSERT_EQ(exported_.exit_code, 0) << exported_.out << exported_.err;
  }

  static std::string at(const std::string& name) { return "'" + (*dir_ / name).string() + "'"; }
  static std::string data() { return "--data " + at("corridor"); }
  static CliResult run_python(const std::string& arguments) {
    const ScratchDir out;
    const std::string command = std::string(PYTHON3_EXECUTABLE) + " " + arguments + " >'" + (out / "out").string() +
                                "' 2>'" + (out / "err").string() + "'";
    const int status = std::system(command.c_str());
    CliResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = slurp(out / "out");
    result.err = slurp(out / "err");
    return result;
  }
  // A copy of the exported folder with `file` replaced by `content` and model.json's hash of it updated: a folder
  // whose files belong together, but one of them is wrong.
  static fs::path altered_copy(const std::string& name, const std::string& file, const std::string& content) {
    const fs::path copy = *dir_ / name;
    fs::copy(*dir_ / "ts", copy);
    std::ofstream(copy / file, std::ios::binary) << content;
    nlohmann::json record = nlohmann::json::parse(slurp(copy / "model.json"));
    record["files"][file] = "fnv1a64:" + data::to_hex(data::fnv1a64(content));
    std::ofstream(copy / "model.json") << record.dump(2) << "\n";
    return copy;
  }

  static ScratchDir* dir_;
  static CliResult trained_;
  static CliResult exported_;
};

ScratchDir* CliTorchScript::dir_ = nullptr;
CliResult CliTorchScript::trained_;
CliResult CliTorchScript::exported_;

float max_difference(const predictor::Predictions& a, const predictor::Predictions& b) {
  EXPECT_EQ(a.probabilities.size(), b.probabilities.size());
  float worst = 0;
  for (std::size_t i = 0; i < std::min(a.probabilities.size(), b.probabilities.size()); ++i)
    worst = std::max(worst, std::abs(a.probabilities[i] - b.probabilities[i]));
  return worst;
}

// One test per path (each ctest process trains and exports the model once): the same probabilities in predict, the
// same scores in eval --model, a replay in the loop.
TEST_F(CliTorchScript, TheExportedNetworkGivesTheOriginalsProbabilitiesInPredictEvalAndReplay) {
  EXPECT_NE(exported_.out.find("input [batch, 5, 7, 16, 16], logits [batch, 30, 5]"), std::string::npos)
      << exported_.out;
  for (const std::string calibration : {"", " --no-calibration"}) {
    for (const std::string model : {"model", "ts"}) {
      const CliResult r = run_actseq("predict --model " + at(model) + " " + data() + " --threads 1" + calibration +
                                     " --out " + at(model + std::to_string(calibration.size()) + ".bin"));
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    const predictor::Predictions own =
        predictor::read_predictions(*dir_ / ("model" + std::to_string(calibration.size()) + ".bin"));
    const predictor::Predictions scripted =
        predictor::read_predictions(*dir_ / ("ts" + std::to_string(calibration.size()) + ".bin"));
    ASSERT_EQ(own.size(), 4U);
    const float difference = max_difference(own, scripted);
    EXPECT_LE(difference, 1e-5F) << calibration;
    std::printf("predict%s: largest |difference| of the two folders' probabilities %.2g\n", calibration.c_str(),
                static_cast<double>(difference));
    EXPECT_EQ(scripted.header.source,
              calibration.empty() ? "model:tiny-torchscript+calibration" : "model:tiny-torchscript");
    EXPECT_EQ(scripted.header.dataset_content_hash, own.header.dataset_content_hash);
  }

  const CliResult own = run_actseq("eval " + data() + " --model " + at("model") + " --threads 1 --out " + at("e1"));
  const CliResult scripted = run_actseq("eval " + data() + " --model " + at("ts") + " --threads 1 --out " + at("e2"));
  ASSERT_EQ(own.exit_code, 0) << own.err;
  ASSERT_EQ(scripted.exit_code, 0) << scripted.err;
  EXPECT_EQ(scripted.out.rfind("model:tiny-torchscript+calibration on test (4 samples, auto truth): mAP ", 0), 0U)
      << scripted.out;
  const nlohmann::json a = nlohmann::json::parse(slurp(*dir_ / "e1/metrics.json"));
  const nlohmann::json b = nlohmann::json::parse(slurp(*dir_ / "e2/metrics.json"));
  EXPECT_NEAR(a["mean_ap"].get<double>(), b["mean_ap"].get<double>(), 1e-4);
  EXPECT_NEAR(a["top1"].get<double>(), b["top1"].get<double>(), 1e-9);

  // actseq calibrate refits a TorchScript folder's calibration on the logits it gives, and records the new file.
  fs::copy(*dir_ / "ts", *dir_ / "ts-refit");
  const CliResult refit = run_actseq("calibrate --model " + at("ts-refit") + " " + data() + " --threads 1");
  ASSERT_EQ(refit.exit_code, 0) << refit.err;
  const nlohmann::json record = nlohmann::json::parse(slurp(*dir_ / "ts-refit/model.json"));
  EXPECT_EQ(record["files"]["calibration.json"],
            "fnv1a64:" + data::to_hex(data::fnv1a64(slurp(*dir_ / "ts-refit/calibration.json"))));
  const nlohmann::json refitted = nlohmann::json::parse(slurp(*dir_ / "ts-refit/calibration.json"));
  const nlohmann::json original = nlohmann::json::parse(slurp(*dir_ / "model/calibration.json"));
  EXPECT_NEAR(refitted["temperature"].get<double>(), original["temperature"].get<double>(), 1e-4);

#ifdef ACTSEQ_TEST_REPLAY  // actseq-replay (SUMO and LibTorch) is built
  const CliResult replay =
      run_actseq("replay --scenario '" + std::string(ACTSEQ_SCENARIO_DIR) + "/intersection4.json' --model " + at("ts") +
                 " --ego none --duration 25 --threads 1 --no-video --quiet --out " + at("replay"));
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  const nlohmann::json m = nlohmann::json::parse(slurp(*dir_ / "replay/metrics.json"));
  EXPECT_GT(m["counts"]["predictions"].get<std::size_t>(), 0U) << m.dump();
  EXPECT_GT(m["sumo_truth"]["pairs"].get<std::size_t>(), 0U) << m.dump();
#endif
}

// A folder whose files belong together (model.json's hashes match) but whose model is wrong: no TorchScript, a
// damaged archive, or made for other input layers than torchscript.json promises.
TEST_F(CliTorchScript, BrokenTorchScriptFoldersAreRefusedAtLoadWithOneLine) {
  const fs::path bad = altered_copy("damaged", "torchscript.pt", "print('not a model')\n");
  const CliResult r = run_actseq("predict --model '" + bad.string() + "' " + data() + " --out " + at("bad.bin"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  ASSERT_EQ(r.err_lines().size(), 1U) << r.err;
  EXPECT_NE(r.err.find((bad / "torchscript.pt").string() + ": not a TorchScript file (truncated or damaged"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(*dir_ / "bad.bin"));

  // A damaged archive: its largest tensor record (a weight) cut short, or the file cut in half. torch::jit::load
  // reads past a short record (garbage weights, or SIGSEGV); the tensor-record check refuses both first.
  const std::string exported = slurp(*dir_ / "ts/torchscript.pt");
  std::string short_record = exported;
  predictor::ZipRecord largest;
  for (const predictor::ZipRecord& record : predictor::read_zip_records(exported, "torchscript.pt"))
    if (record.size > largest.size) largest = record;
  ASSERT_TRUE(shorten_zip_record(short_record, largest.name, static_cast<std::uint32_t>(largest.size / 2)));
  const std::vector<std::pair<std::string, std::string>> damaged = {
      {"short_record", short_record}, {"truncated", exported.substr(0, exported.size() / 2)}};
  for (const auto& [name, content] : damaged) {
    const fs::path folder = altered_copy(name, "torchscript.pt", content);
    const CliResult d =
        run_actseq("predict --model '" + folder.string() + "' " + data() + " --threads 1 --out " + at(name + ".bin"));
    EXPECT_EQ(d.exit_code, 3) << name << ": " << d.err;
    ASSERT_EQ(d.err_lines().size(), 1U) << d.err;
    std::printf("%s", d.err.c_str());
    EXPECT_NE(d.err.find((folder / "torchscript.pt").string() + ": " +
                         (name == "truncated" ? "not a TorchScript file (truncated or damaged"
                                              : "record \"" + largest.name + "\" holds")),
              std::string::npos)
        << d.err;
    EXPECT_FALSE(fs::exists(*dir_ / (name + ".bin")));
  }

  nlohmann::json spec = nlohmann::json::parse(slurp(*dir_ / "ts/torchscript.json"));
  for (const char* layer : {"turn left", "turn straight", "turn right"}) spec["input"]["layers"].push_back(layer);
  const fs::path wrong = altered_copy("other_layers", "torchscript.json", spec.dump(2) + "\n");
  const CliResult e =
      run_actseq("eval " + data() + " --model '" + wrong.string() + "' --threads 1 --out " + at("wrong-eval"));
  EXPECT_EQ(e.exit_code, 3) << e.err;
  ASSERT_EQ(e.err_lines().size(), 1U) << e.err;
  std::printf("%s%s", r.err.c_str(), e.err.c_str());  // the two lines a user sees
  EXPECT_NE(e.err.find((wrong / "torchscript.pt").string() +
                       ": forward does not take the input torchscript.json describes, a float32 tensor "
                       "[2, 5, 10, 16, 16]"),
            std::string::npos)
      << e.err;
  EXPECT_FALSE(fs::exists(*dir_ / "wrong-eval"));
}

}  // namespace
}  // namespace actseq::test
