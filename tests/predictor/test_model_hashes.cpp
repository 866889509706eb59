// A model folder is one thing: model.json's content hashes tie config.json, weights.pt and calibration.json, and
// every reader refuses a file that is not the recorded one, a malformed model.json or a folder without hashes, with
// one InputError (exit 3) naming the file.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/calibration.hpp"
#include "actseq/predictor/model_files.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "actseq/test/tiny_model.hpp"

namespace actseq::predictor {
namespace {

namespace fs = std::filesystem;

ModelConfig tiny() { return parse_model_config(test::tiny_model_config(), "tiny"); }

// config.json + weights.pt of seeded random weights + calibration.json, hashed as a training run leaves them.
void make_model(const ModelFolder& folder, std::uint64_t seed) {
  fs::create_directories(folder.root());
  torch::manual_seed(seed);
  ActionNet net(tiny());
  save_weights(net, folder.weights_file());
  folder.write_config(tiny());
  CalibrationRecord calibration;
  calibration.calibration.temperature = 1.5;
  calibration.calibration.bias = {0.5, 0, 0, -0.5, 0};
  write_file_atomically(folder.calibration_file(), format_calibration(calibration));
  folder.write_record(R"({"config": "tiny", "seed": 1})");
}

// The message of the InputError that loading `folder` gives (also its exit code, 3).
std::string refusal(const ModelFolder& folder, CalibrationUse use = CalibrationUse::apply) {
  try {
    Network::load(folder.root(), 1, use);
  } catch (const InputError& e) {
    EXPECT_EQ(e.exit_code(), 3);
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
    return what;
  }
  ADD_FAILURE() << "loaded " << folder.root();
  return {};
}

bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

class ModelHashes : public ::testing::Test {
 protected:
  void SetUp() override { make_model(folder_, 1); }
  test::ScratchDir dir_{"model_hashes"};
  ModelFolder folder_{dir_ / "m"};
};

TEST_F(ModelHashes, ASavedFolderRecordsItsThreeFilesAndLoads) {
  const nlohmann::json record = nlohmann::json::parse(read_file(folder_.record_file()));
  EXPECT_EQ(record.at("seed"), 1);  // the training facts are kept beside the hashes
  ASSERT_EQ(record.at("files").size(), 3U);
  for (const char* name : {"config.json", "weights.pt", "calibration.json"}) {
    const std::string hash = record.at("files").at(name);
    EXPECT_TRUE(starts_with(hash, "fnv1a64:")) << hash;
    EXPECT_EQ(hash.size(), 8U + 16U) << hash;
  }
  Network network = Network::load(folder_.root(), 1);
  ASSERT_TRUE(network.calibration().has_value());
  EXPECT_DOUBLE_EQ(network.calibration()->temperature, 1.5);
  EXPECT_EQ(network.name(), "tiny+calibration");
  EXPECT_TRUE(network.calibration_note().empty());
  EXPECT_EQ(Network::load(folder_.root(), 1, CalibrationUse::off).name(), "tiny");
}

TEST_F(ModelHashes, AnEditedConfigThatKeepsTheShapesIsRefusedNamingIt) {
  // Dropout changes no tensor shape: before hashes, these weights loaded under the edited name.
  ModelConfig edited = tiny();
  edited.dropout = 0.25;
  edited.name = "tiny-edited";
  folder_.write_config(edited);
  const std::string what = refusal(folder_);
  EXPECT_TRUE(starts_with(what, folder_.config_file().string() + ": content hash fnv1a64:")) << what;
  EXPECT_NE(what.find("is not the fnv1a64:"), std::string::npos) << what;
  EXPECT_NE(what.find("do not belong together"), std::string::npos) << what;
  // --no-calibration checks the folder all the same.
  EXPECT_TRUE(starts_with(refusal(folder_, CalibrationUse::off), folder_.config_file().string() + ":"));
}

TEST_F(ModelHashes, WeightsOfAnotherRunWithTheSameShapesAreRefusedNamingThem) {
  const ModelFolder other(dir_ / "other");
  make_model(other, 2);
  fs::copy_file(other.weights_file(), folder_.weights_file(), fs::copy_options::overwrite_existing);
  EXPECT_TRUE(starts_with(refusal(folder_), folder_.weights_file().string() + ": content hash")) << refusal(folder_);
}

TEST_F(ModelHashes, AChangedMissingOrUnrecordedCalibrationIsRefusedNamingIt) {
  const std::string calibration = folder_.calibration_file().string();
  const std::string good = read_file(folder_.calibration_file());
  CalibrationRecord changed;
  changed.calibration.temperature = 3.0;
  write_file_atomically(folder_.calibration_file(), format_calibration(changed));
  EXPECT_TRUE(starts_with(refusal(folder_), calibration + ": content hash")) << refusal(folder_);
  // A refit replaces it: calibrate neither reads nor checks the old one.
  EXPECT_NO_THROW(Network::load(folder_.root(), 1, CalibrationUse::refit));

  fs::remove(folder_.calibration_file());
  EXPECT_EQ(refusal(folder_), calibration + ": missing, but model.json records it as part of the model");

  // Hashed without a calibration, then one appears (fitted for other weights, or a calibrate that was killed).
  folder_.record_hashes();
  Network uncalibrated = Network::load(folder_.root(), 1);
  EXPECT_FALSE(uncalibrated.calibration().has_value());
  EXPECT_EQ(uncalibrated.calibration_note(), folder_.root().string() +
                                                 " has no calibration.json: its probabilities are uncalibrated "
                                                 "(actseq calibrate fits one)");
  write_file_atomically(folder_.calibration_file(), good);
  EXPECT_EQ(refusal(folder_), calibration +
                                  ": not recorded in model.json (fitted for other weights, or by a calibrate that did "
                                  "not finish): run actseq calibrate again, or remove it");
}

TEST_F(ModelHashes, AMalformedModelJsonIsAnInputErrorNamingIt) {
  const std::string record = folder_.record_file().string();
  const nlohmann::json good = nlohmann::json::parse(read_file(folder_.record_file()));
  const auto refused_with = [&](const std::string& text, const std::string& expected) {
    write_file_atomically(folder_.record_file(), text);
    const std::string what = refusal(folder_);
    EXPECT_TRUE(starts_with(what, record + ": " + expected)) << what;
  };
  refused_with("{\"files\": ", "not JSON");
  refused_with("[1, 2]", "expected a JSON object");
  refused_with(R"({"files": {"config.json": "fnv1a64:0123"}})",
               R"("files".config.json: expected "fnv1a64:" and 16 hex digits)");
  refused_with(R"({"files": "all"})", R"("files" must map file names to content hashes)");
  refused_with(R"({"files": {"config.json": 7}})", R"("files".config.json: expected)");
  nlohmann::json extra = good;
  extra["files"]["log.csv"] = good["files"]["config.json"];
  refused_with(extra.dump(), R"("files" names 'log.csv', not a file of a model folder)");
  nlohmann::json no_weights = good;
  no_weights["files"].erase("weights.pt");
  refused_with(no_weights.dump(), R"("files" has no hash of weights.pt)");
  refused_with(R"({"files": {}, "files": {}})", "");  // a key named twice (strict JSON): still this file's error
}

TEST_F(ModelHashes, AFolderWithoutHashesIsRefusedWithTheWayToAdoptIt) {
  nlohmann::json old = nlohmann::json::parse(read_file(folder_.record_file()));
  old.erase("files");
  write_file_atomically(folder_.record_file(), old.dump());
  fs::remove(folder_.calibration_file());
  const std::string hint = "`actseq calibrate --model " + folder_.root().string() +
                           " --data DATASET` takes its files as they are, fits a calibration and records them";
  EXPECT_EQ(refusal(folder_), folder_.record_file().string() +
                                  ": records no content hashes of config.json and weights.pt (a model from before "
                                  "they were recorded); " +
                                  hint);
  EXPECT_FALSE(folder_.has_hashes());
  fs::remove(folder_.record_file());
  EXPECT_TRUE(starts_with(refusal(folder_), folder_.record_file().string() + ": missing:")) << refusal(folder_);
  EXPECT_NE(refusal(folder_).find(hint), std::string::npos);

  folder_.record_hashes();  // what calibrate does to adopt one
  EXPECT_TRUE(folder_.has_hashes());
  EXPECT_NO_THROW(Network::load(folder_.root(), 1));
}

TEST_F(ModelHashes, AResumeRefusesAnEditedConfigJsonButNotAFolderFromBeforeHashes) {
  write_file_atomically(folder_.checkpoint_file(), "a checkpoint");
  EXPECT_TRUE(folder_.check_training_start(true, tiny()));
  ModelConfig edited = tiny();
  edited.dropout = 0.25;
  folder_.write_config(edited);
  try {
    folder_.check_training_start(true, edited);  // --resume without --config: the folder's (edited) config
    FAIL() << "resumed an edited config.json";
  } catch (const InputError& e) {
    EXPECT_TRUE(starts_with(e.what(), folder_.config_file().string() + ": content hash")) << e.what();
    EXPECT_NE(std::string(e.what()).find("--resume continues only the configuration it was trained with"),
              std::string::npos);
  }
  nlohmann::json old = nlohmann::json::parse(read_file(folder_.record_file()));
  old.erase("files");
  write_file_atomically(folder_.record_file(), old.dump());
  EXPECT_TRUE(folder_.check_training_start(true, edited));  // hashed at its next epoch
}

}  // namespace
}  // namespace actseq::predictor
