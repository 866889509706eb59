// The model folder: the training log's codec (round trip, damaged rows naming file and line), and the checks before a
// training run writes into a folder or continues it, with the messages a user reads.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "actseq/test/tiny_model.hpp"

namespace actseq::predictor {
namespace {

namespace fs = std::filesystem;

ModelConfig tiny() { return parse_model_config(test::tiny_model_config(R"({"epochs": 2})"), "tiny"); }

// Values the log's fixed precisions write exactly (binary fractions, few digits).
std::vector<EpochRecord> two_epochs() {
  EpochRecord first{1, 0.0001, 1.25, 1.5, 0.375, {0.5, 0.25, 0.125, 0.0625, 0.75}, 212.5, 0.0625, 12.5};
  EpochRecord second{2, 5e-05, 0.875, 1.125, 0.5, {0.625, 0.375, 0.25, 0.125, 0.875}, 230.5, 0.125, 11.5};
  return {first, second};
}

void expect_same(const EpochRecord& a, const EpochRecord& b) {
  EXPECT_EQ(a.epoch, b.epoch);
  EXPECT_EQ(a.learning_rate, b.learning_rate);
  EXPECT_EQ(a.train_loss, b.train_loss);
  EXPECT_EQ(a.val_loss, b.val_loss);
  EXPECT_EQ(a.val_mean_ap, b.val_mean_ap);
  EXPECT_EQ(a.val_ap, b.val_ap);
  EXPECT_EQ(a.samples_per_s, b.samples_per_s);
  EXPECT_EQ(a.data_wait_share, b.data_wait_share);
  EXPECT_EQ(a.seconds, b.seconds);
}

TEST(TrainingLog, RowsRoundTripAndAResumeReadsOnlyTheCheckpointsEpochs) {
  const std::string text = format_training_log(two_epochs());
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "epoch,learning_rate,train_loss,val_loss,val_mean_ap,ap_c,ap_tl,ap_tr,ap_ll,ap_lr,samples_per_s,"
            "data_wait_share,seconds");
  EXPECT_NE(text.find("\n1,0.0001,1.250000,1.500000,0.375000,0.500000,"), std::string::npos) << text;
  const std::vector<EpochRecord> back = parse_training_log(text, "log.csv", 10);
  ASSERT_EQ(back.size(), 2U);
  expect_same(back[0], two_epochs()[0]);
  expect_same(back[1], two_epochs()[1]);
  // A checkpoint of epoch 1 with a log that went on (killed between the two writes): the rows it has.
  ASSERT_EQ(parse_training_log(text, "log.csv", 1).size(), 1U);
}

void expect_log_error(const std::string& text, const std::string& expected) {
  try {
    parse_training_log(text, "m/log.csv", 10);
    FAIL() << "accepted " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), expected);
  }
}

TEST(TrainingLog, ADamagedRowIsAnInputErrorNamingFileAndLine) {
  const std::string good = format_training_log(two_epochs());
  expect_log_error(good + "3,0.0001,x,0,0,0,0,0,0,0,0,0,0\n", "m/log.csv:4: not a number in the training log");
  expect_log_error(good.substr(0, good.find('\n') + 1) + "1,0.0001,0.5\n",
                   "m/log.csv:2: expected 13 columns in the training log");
}

TEST(ModelFolder, EveryFileHasItsOneName) {
  const ModelFolder folder("models/cpu");
  EXPECT_EQ(folder.config_file(), fs::path("models/cpu/config.json"));
  EXPECT_EQ(folder.weights_file(), fs::path("models/cpu/weights.pt"));
  EXPECT_EQ(folder.checkpoint_file(), fs::path("models/cpu/checkpoint.pt"));
  EXPECT_EQ(folder.log_file(), fs::path("models/cpu/log.csv"));
  EXPECT_EQ(folder.curves_file(), fs::path("models/cpu/curves.png"));
  EXPECT_EQ(folder.record_file(), fs::path("models/cpu/model.json"));
}

TEST(ModelFolder, WrittenConfigAndLogReadBack) {
  test::ScratchDir dir("model_folder");
  const ModelFolder folder(dir.path());
  EXPECT_TRUE(folder.read_log(5).empty());  // no log yet: a run killed in its first epoch
  folder.write_config(tiny());
  folder.write_log(two_epochs());
  EXPECT_EQ(folder.read_config(), tiny());
  ASSERT_EQ(folder.read_log(5).size(), 2U);
  expect_same(folder.read_log(5)[1], two_epochs()[1]);
}

void expect_config_error(const std::function<void()>& call, const std::string& expected) {
  try {
    call();
    FAIL() << "accepted; expected: " << expected;
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), expected);
  }
}

TEST(ModelFolder, ATrainingStartRefusesToOverwriteAModelOrResumeNothingOrAnotherConfiguration) {
  test::ScratchDir dir("training_start");
  const ModelFolder folder(dir / "m");
  fs::create_directories(folder.root());
  const std::string name = folder.root().string();
  EXPECT_FALSE(folder.check_training_start(false, tiny()));  // an empty folder: a fresh run
  expect_config_error([&] { folder.check_training_start(true, tiny()); },
                      "train --resume: " + name + " has no checkpoint.pt to continue from");

  folder.write_config(tiny());
  expect_config_error([&] { folder.check_training_start(false, tiny()); },
                      "train: " + name + " already holds a model; --resume continues it, or choose another --out");
  ModelConfig more_epochs = tiny();
  more_epochs.training.epochs = 5;
  EXPECT_FALSE(folder.check_training_start(true, more_epochs));  // killed before epoch 1 ended: starts over
  ModelConfig wider = tiny();
  wider.hidden = {32};
  expect_config_error([&] { folder.check_training_start(true, wider); },
                      "train --resume: the configuration differs from the one " + name +
                          " was trained with (only training.epochs may change)");
  write_file_atomically(folder.checkpoint_file(), "a checkpoint");
  EXPECT_TRUE(folder.check_training_start(true, more_epochs));
}

TEST(ModelFolder, AResumedRunMustShareTheDatasetSeedAndSubset) {
  test::ScratchDir dir("resumed_run");
  const ModelFolder folder(dir / "m");
  fs::create_directories(folder.root());
  const std::string name = folder.root().string();
  const TrainingState stored{1, 7, 0xabcULL};
  const TrainingRun same{"data", 0xabcULL, 7, 1, {}};
  folder.check_resumed_run(stored, same);  // no model.json yet: nothing recorded to differ from

  TrainingRun other_data = same;
  other_data.dataset_hash = 0xdefULL;
  expect_config_error([&] { folder.check_resumed_run(stored, other_data); },
                      "train --resume: " + name + " was trained on dataset 0000000000000abc, data is 0000000000000def");
  TrainingRun other_seed = same;
  other_seed.seed = 8;
  expect_config_error([&] { folder.check_resumed_run(stored, other_seed); },
                      "train --resume: " + name + " was trained with --seed 7, not 8");

  write_file_atomically(folder.record_file(),
                        nlohmann::json{{"train_every", 2}, {"exclude_maps", {"a-", "b-"}}}.dump());
  TrainingRun recorded = same;
  recorded.train_every = 2;
  recorded.exclude_map_prefixes = {"a-", "b-"};
  folder.check_resumed_run(stored, recorded);
  expect_config_error(
      [&] { folder.check_resumed_run(stored, same); },
      "train --resume: " + name + " was trained with --train-every 2 and --exclude-maps 'a-,b-', not 1 and ''");
  write_file_atomically(folder.record_file(), "{not json");
  EXPECT_THROW(folder.check_resumed_run(stored, recorded), InputError);
}

}  // namespace
}  // namespace actseq::predictor
