// The LibTorch network and its training: shapes per configuration, learning on a tiny batch, weight files
// (round trip, damaged files, Python's torch.load), Network::load + predict as the inference path, and
// train/resume/predict end to end on a tiny dataset.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/calibration.hpp"
#include "actseq/predictor/model_files.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/predictor/predictions.hpp"
#include "actseq/predictor/trainer.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "actseq/test/tiny_model.hpp"
#include "actseq/test/zip_writer.hpp"
#include "actseq/training/calibrate_model.hpp"
#include "actseq/training/train_model.hpp"
#include "raster_test_data.hpp"

namespace actseq::predictor {
namespace {

namespace fs = std::filesystem;

const std::string kTinyConfig = test::tiny_model_config(
    R"({"batch_size": 8, "epochs": 2, "epoch_samples": 24, "learning_rate": 0.001, "loader_workers": 2})");

ModelConfig tiny() { return parse_model_config(kTinyConfig, "tiny"); }

torch::Tensor input_for(const ModelConfig& c, std::int64_t batch, std::uint64_t seed) {
  torch::manual_seed(seed);
  return torch::rand({batch, 5, 7, c.resolution_px, c.resolution_px});
}

torch::Tensor eval_output(ActionNet& net, const torch::Tensor& input) {
  net->eval();
  torch::NoGradGuard no_grad;
  return net->forward(input);
}

TEST(ActionNet, EveryConfigurationMapsFiveFramesToThirtyStepsOfFiveClasses) {
  std::vector<ModelConfig> configs = {tiny(), read_model_config(std::string(ACTSEQ_SOURCE_DIR) + "/configs/cpu.json"),
                                      read_model_config(std::string(ACTSEQ_SOURCE_DIR) + "/configs/paper.json")};
  for (const ModelConfig& c : configs) {
    ActionNet net(c);
    const torch::Tensor out = eval_output(net, input_for(c, 2, 1));
    EXPECT_EQ(out.sizes(), (std::vector<std::int64_t>{2, 30, 5})) << c.name;
    EXPECT_TRUE(torch::isfinite(out).all().item<bool>()) << c.name;
    EXPECT_GT(net->parameter_count(), 0) << c.name;
  }
}

TEST(ActionNet, AFewAdamStepsOnATinyBatchLowerTheLoss) {
  torch::manual_seed(3);
  ActionNet net(tiny());
  const torch::Tensor input = input_for(net->config(), 8, 4);
  const torch::Tensor labels = torch::randint(0, 5, {8, 30}, torch::kLong);
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-2));
  auto loss_now = [&] {
    return torch::nn::functional::cross_entropy(net->forward(input).reshape({-1, 5}), labels.reshape({-1}));
  };
  net->train();
  const double first = loss_now().item<double>();
  for (int i = 0; i < 40; ++i) {
    adam.zero_grad();
    torch::Tensor loss = loss_now();
    loss.backward();
    adam.step();
  }
  EXPECT_LT(loss_now().item<double>(), 0.7 * first);
}

TEST(ModelFiles, WeightsRoundTripGiveIdenticalOutputs) {
  test::ScratchDir dir("weights");
  torch::manual_seed(5);
  ActionNet trained(tiny());
  torch::manual_seed(6);
  ActionNet other(tiny());
  const torch::Tensor input = input_for(tiny(), 3, 7);
  ASSERT_FALSE(torch::equal(eval_output(trained, input), eval_output(other, input)));  // the check below can fail
  save_weights(trained, dir / "net.pt");
  load_weights(other, dir / "net.pt");
  EXPECT_TRUE(torch::equal(eval_output(trained, input), eval_output(other, input)));
}

void expect_input_error(ActionNet& net, const fs::path& path, const std::string& needle) {
  try {
    load_weights(net, path);
    FAIL() << "accepted " << path;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

TEST(ModelFiles, TruncatedForeignAndMismatchedWeightsAreOneLineErrors) {
  test::ScratchDir dir("bad_weights");
  ActionNet net(tiny());
  save_weights(net, dir / "net.pt");
  const std::string bytes = read_file(dir / "net.pt");
  write_file_atomically(dir / "truncated.pt", bytes.substr(0, bytes.size() / 2));
  expect_input_error(net, dir / "truncated.pt", "truncated or damaged");
  write_file_atomically(dir / "text.pt", "this is not a weights file\n");
  expect_input_error(net, dir / "text.pt", "not a weights file");

  ModelConfig wider = tiny();
  wider.layers[0].channels = 6;  // same names, other shapes
  ActionNet wide(wider);
  expect_input_error(wide, dir / "net.pt", "tensor \"layer0.weight\" is [4, 7, 3, 3]");
  ModelConfig deeper = tiny();
  deeper.hidden = {16, 16};  // a tensor the file lacks
  ActionNet deep(deeper);
  expect_input_error(deep, dir / "net.pt", "has no tensor \"hidden");
}

TEST(ModelFiles, PythonsTorchLoadReadsTheStateDict) {
  test::ScratchDir dir("python_load");
  torch::manual_seed(8);
  ActionNet net(tiny());
  save_weights(net, dir / "net.pt");
  double expected = 0;
  for (const auto& item : net->named_parameters()) expected += item.value().sum().item<double>();
  const std::string script = dir.path().string() + "/load.py";
  std::ofstream(script) << "import sys, torch\n"
                           "state = torch.load(sys.argv[1])\n"
                           "assert isinstance(state, dict), type(state)\n"
                           "assert tuple(state['layer0.weight'].shape) == (4, 7, 3, 3)\n"
                           "print(len(state), sum(float(v.sum()) for k, v in state.items() if 'running' not in k "
                           "and 'num_batches' not in k))\n";
  const std::string command =
      std::string(PYTHON3_EXECUTABLE) + " " + script + " " + (dir / "net.pt").string() + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char line[512] = {};
  std::string output;
  while (fgets(line, sizeof line, pipe) != nullptr) output += line;
  ASSERT_EQ(pclose(pipe), 0) << output;
  std::size_t tensors = 0;
  double sum = 0;
  ASSERT_EQ(std::sscanf(output.c_str(), "%zu %lf", &tensors, &sum), 2) << output;
  EXPECT_EQ(tensors, net->named_parameters().size() + net->named_buffers().size());
  EXPECT_NEAR(sum, expected, 1e-3 * (1 + std::abs(expected)));
}

// A model folder of the tiny config with seeded random weights, and the same network built by hand.
TEST(Network, LoadAndPredictGiveTheSoftmaxOfTheFoldersNetworkBitForBit) {
  test::ScratchDir dir("network");
  const ModelFolder folder(dir.path());
  torch::manual_seed(9);
  ActionNet reference(tiny());
  save_weights(reference, folder.weights_file());
  folder.write_config(tiny());
  folder.write_record("{}");  // hashed, without a calibration: the plain softmax

  Network network = Network::load(dir.path(), 1);
  EXPECT_EQ(network.name(), "tiny");
  EXPECT_FALSE(network.calibration_note().empty());
  EXPECT_EQ(network.raster_spec().floats_per_sample(), tiny().raster_spec().floats_per_sample());
  const torch::Tensor input = input_for(tiny(), 3, 10);
  const std::vector<float> rasters(input.data_ptr<float>(), input.data_ptr<float>() + input.numel());
  const std::vector<float> p = network.predict(rasters, 3);
  const torch::Tensor expected = torch::softmax(eval_output(reference, input), -1).contiguous();
  ASSERT_EQ(p.size(), static_cast<std::size_t>(expected.numel()));
  EXPECT_TRUE(std::equal(p.begin(), p.end(), expected.data_ptr<float>()));
  EXPECT_THROW(network.predict(std::span<const float>(rasters).first(rasters.size() - 1), 3), Error);

  const ModelFolder untrained(dir / "untrained");  // a config without weights: one line naming weights.pt
  fs::create_directories(untrained.root());
  untrained.write_config(tiny());
  try {
    Network::load(untrained.root(), 1);
    FAIL() << "loaded a folder without weights";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(untrained.weights_file().string() + ": no weights: train the model first"),
              std::string::npos)
        << e.what();
  }
}

// Training end to end on ten corridor samples (train) and four (val).
class TrainModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<data::Sample> train;
    std::vector<data::Sample> val;
    for (int i = 0; i < 14; ++i) {
      data::Sample s =
          test::target_only_sample("scene-" + std::to_string(i), 6.0F + static_cast<float>(i), 0.0F, 40.0 + 8 * i, 0.5);
      s.agents.push_back(test::other_agent("other", 8.0F, 3.5F, 9.0F, 0.0F, 0));
      if (i % 3 == 0) {
        for (std::size_t k = 10; k < 30; ++k) s.future_labels[k] = data::Action::change_left;
      }
      if (i % 2 == 1) s.map_key = "other-corridor.xml";  // a second "scenario": the odd positions of each split
      (i < 10 ? train : val).push_back(std::move(s));
    }
    // Two more splits for the calibration: futures of cruise only, and of a lane change left from the first step.
    std::vector<data::Sample> cruise;
    std::vector<data::Sample> changes;
    for (int i = 0; i < 4; ++i) {
      data::Sample s = test::target_only_sample("calib-" + std::to_string(i), 7.0F + static_cast<float>(i), 0.0F,
                                                60.0 + 10 * i, 0.5);
      cruise.push_back(s);
      s.scene = "calib-ll-" + std::to_string(i);  // sample ids are unique in a dataset
      s.future_labels.assign(30, data::Action::change_left);
      changes.push_back(std::move(s));
    }
    data::DatasetBuildOptions options;
    options.unit_count = 4;
    data::DatasetWriter writer(data_.path(), options);
    writer.add_map("corridor.xml", map::format_argoverse1_xml(test::three_lane_corridor()));
    writer.add_map("other-corridor.xml", map::format_argoverse1_xml(test::three_lane_corridor()));
    writer.write_unit(data::BuildUnit(0), "train", train);
    writer.write_unit(data::BuildUnit(1), "val", val);
    writer.write_unit(data::BuildUnit(2), "cruise", cruise);
    writer.write_unit(data::BuildUnit(3), "changes", changes);
    writer.finalize();
    write_file_atomically(dir_ / "tiny.json", kTinyConfig);
  }

  training::TrainOptions options(const fs::path& out) const {
    training::TrainOptions o;
    o.dataset = data_.path();
    o.config = dir_ / "tiny.json";
    o.out = out;
    o.seed = 11;
    return o;
  }

  test::ScratchDir data_{"train_data"};
  test::ScratchDir dir_{"train_out"};
};

std::map<std::string, torch::Tensor> weights_of(const fs::path& model) {
  const ModelFolder folder(model);
  ActionNet net(folder.read_config());
  load_weights(net, folder.weights_file());
  std::map<std::string, torch::Tensor> state;
  for (const auto& item : net->named_parameters()) state[item.key()] = item.value().clone();
  for (const auto& item : net->named_buffers()) state[item.key()] = item.value().clone();
  return state;
}

TEST_F(TrainModelTest, ResumingAfterAnEpochGivesTheWeightsOfAnUninterruptedRun) {
  const training::TrainResult whole = training::train_model(options(dir_ / "whole"));
  ASSERT_EQ(whole.history.size(), 2U);
  const ModelFolder whole_folder(dir_ / "whole");
  for (const fs::path& file : {whole_folder.config_file(), whole_folder.weights_file(), whole_folder.checkpoint_file(),
                               whole_folder.log_file(), whole_folder.curves_file(), whole_folder.record_file()}) {
    EXPECT_TRUE(fs::exists(file)) << file;
  }

  training::TrainOptions first = options(dir_ / "split");
  first.epochs = 1;  // a run killed after its first epoch
  training::train_model(first);
  training::TrainOptions rest = options(dir_ / "split");
  rest.resume = true;
  rest.config.clear();  // the folder's config.json, with epochs from the file: 2
  rest.epochs = 2;
  const training::TrainResult resumed = training::train_model(rest);
  EXPECT_EQ(resumed.epochs_run, 1U);
  ASSERT_EQ(resumed.history.size(), 2U);
  EXPECT_DOUBLE_EQ(resumed.history[1].train_loss, whole.history[1].train_loss);

  const auto a = weights_of(dir_ / "whole");
  const auto b = weights_of(dir_ / "split");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, tensor] : a) EXPECT_TRUE(torch::equal(tensor, b.at(name))) << name;
  // The calibration fitted at the end follows from the weights and the data alone.
  EXPECT_EQ(read_file(whole_folder.calibration_file()), read_file(ModelFolder(dir_ / "split").calibration_file()));

  // A different seed gives different weights: the equality above is not trivially true.
  training::TrainOptions other = options(dir_ / "other");
  other.seed = 12;
  training::train_model(other);
  EXPECT_FALSE(torch::equal(a.at("output.weight"), weights_of(dir_ / "other").at("output.weight")));
}

TEST_F(TrainModelTest, RefusesToOverwriteAModelOrResumeWithAnotherConfig) {
  training::TrainOptions o = options(dir_ / "model");
  o.epochs = 1;
  training::train_model(o);
  EXPECT_THROW(training::train_model(o), ConfigError);  // no --resume: the model stays
  ModelConfig changed = tiny();
  changed.hidden = {32};
  write_file_atomically(dir_ / "changed.json", format_model_config(changed));
  training::TrainOptions resume = o;
  resume.resume = true;
  resume.config = dir_ / "changed.json";
  EXPECT_THROW(training::train_model(resume), ConfigError);
  training::TrainOptions missing = options(dir_ / "empty");
  missing.resume = true;
  EXPECT_THROW(training::train_model(missing), ConfigError);  // nothing to resume
  training::TrainOptions inside = options(data_ / "model");
  EXPECT_THROW(training::train_model(inside), ConfigError);  // an output inside the dataset
}

TEST_F(TrainModelTest, ResumeRefusesACheckpointWithAShortTensorRecord) {
  training::TrainOptions o = options(dir_ / "model");
  o.epochs = 1;
  training::train_model(o);
  const ModelFolder folder(o.out);
  std::string bytes = read_file(folder.checkpoint_file());
  ASSERT_TRUE(test::shorten_zip_record(bytes, "archive/data/0", 7));  // the first tensor, cut mid-element
  write_file_atomically(folder.checkpoint_file(), bytes);
  o.resume = true;
  o.epochs = 2;
  try {
    training::train_model(o);
    ADD_FAILURE() << "resumed from a damaged checkpoint";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(folder.checkpoint_file().string() + ": record \"archive/data/0\"", 0), 0U)
        << e.what();
  }
}

TEST_F(TrainModelTest, ARunKilledBeforeItsFirstEpochEndedStartsOverOnResume) {
  training::TrainOptions killed = options(dir_ / "killed");
  fs::create_directories(killed.out);  // what a kill during epoch 1 leaves: the config, no checkpoint
  ModelFolder(killed.out).write_config(tiny());
  killed.resume = true;
  EXPECT_EQ(training::train_model(killed).epochs_run, 2U);
  training::train_model(options(dir_ / "whole"));
  const auto a = weights_of(dir_ / "whole");
  const auto b = weights_of(dir_ / "killed");
  for (const auto& [name, tensor] : a) EXPECT_TRUE(torch::equal(tensor, b.at(name))) << name;
}

TEST_F(TrainModelTest, TrainingSubsetsSkipSamplesOrLeaveMapsOutAndAreRecorded) {
  // Every 2nd training sample and "every sample not of other-*" are the same positions (the odd ones are
  // other-corridor.xml): the same weights, which differ from training on all ten samples.
  training::TrainOptions every = options(dir_ / "every2");
  every.train_every = 2;
  training::train_model(every);
  training::TrainOptions excluded = options(dir_ / "excluded");
  excluded.exclude_map_prefixes = {"other-"};
  training::train_model(excluded);
  training::train_model(options(dir_ / "all"));
  const auto a = weights_of(dir_ / "every2");
  const auto b = weights_of(dir_ / "excluded");
  for (const auto& [name, tensor] : a) EXPECT_TRUE(torch::equal(tensor, b.at(name))) << name;
  EXPECT_FALSE(torch::equal(a.at("output.weight"), weights_of(dir_ / "all").at("output.weight")));

  const nlohmann::json recorded = nlohmann::json::parse(read_file(ModelFolder(dir_ / "excluded").record_file()));
  EXPECT_EQ(recorded.at("exclude_maps"), nlohmann::json::array({"other-"}));
  EXPECT_EQ(recorded.at("train_every"), 1);
  EXPECT_EQ(nlohmann::json::parse(read_file(ModelFolder(dir_ / "every2").record_file())).at("train_every"), 2);

  training::TrainOptions other_subset = excluded;  // continuing with another subset would mix two experiments
  other_subset.resume = true;
  other_subset.epochs = 3;
  other_subset.exclude_map_prefixes = {"corridor"};
  EXPECT_THROW(training::train_model(other_subset), ConfigError);
  training::TrainOptions nothing = options(dir_ / "nothing");
  nothing.exclude_map_prefixes = {"corridor", "other-"};
  EXPECT_THROW(training::train_model(nothing), ConfigError);         // no training sample left
  EXPECT_FALSE(fs::exists(ModelFolder(nothing.out).config_file()));  // and nothing written
  training::TrainOptions zero = options(dir_ / "zero");
  zero.train_every = 0;
  EXPECT_THROW(training::train_model(zero), ConfigError);
}

TEST_F(TrainModelTest, ADamagedCheckpointOrLogStopsTheResumeWithOneLineNamingTheFile) {
  training::TrainOptions o = options(dir_ / "model");
  o.epochs = 1;
  training::train_model(o);
  training::TrainOptions resume = o;
  resume.resume = true;
  resume.epochs = 2;
  const fs::path log = ModelFolder(dir_ / "model").log_file();
  const std::string good_log = read_file(log);
  write_file_atomically(log, "epoch,...\n1,0.0001,x,0,0,0,0,0,0,0,0,0,0\n");
  try {
    training::train_model(resume);
    FAIL() << "resumed from a damaged log";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(log.string() + ":2"), std::string::npos) << e.what();
  }
  write_file_atomically(log, good_log);
  const fs::path checkpoint = ModelFolder(dir_ / "model").checkpoint_file();
  const std::string bytes = read_file(checkpoint);
  write_file_atomically(checkpoint, bytes.substr(0, bytes.size() / 2));
  try {
    training::train_model(resume);
    FAIL() << "resumed from a truncated checkpoint";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(checkpoint.string()), std::string::npos) << what;
    EXPECT_NE(what.find("not a weights file or checkpoint"), std::string::npos) << what;  // the record check's words
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

// The Trainer alone (what train_model drives): an epoch over a loader reports its progress per batch and follows the
// seed; validation runs without dropout or gradients, so it repeats exactly and leaves the weights alone.
TEST_F(TrainModelTest, TrainerEpochsFollowTheSeedAndValidationRepeatsExactly) {
  const data::DatasetReader dataset(data_.path());
  MapCache maps(dataset);
  const ModelConfig config = tiny();
  LoaderOptions loader_options;
  loader_options.batch_size = config.training.batch_size;
  const auto epoch = [&](Trainer& trainer, std::vector<std::size_t>* progress = nullptr) {
    BatchLoader loader(dataset, "train", config.raster_spec(), {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 0, 1}, loader_options,
                       maps);
    return trainer.train_epoch(loader, [&](std::size_t done, double mean_loss) {
      EXPECT_GT(mean_loss, 0);
      if (progress) progress->push_back(done);
    });
  };
  const auto validation = [&](Trainer& trainer) {
    BatchLoader loader(dataset, "val", config.raster_spec(), {0, 1, 2, 3}, loader_options, maps);
    return trainer.validate(loader);
  };

  Trainer trainer(config, 11, 1);
  std::vector<std::size_t> progress;
  const EpochLoss first = epoch(trainer, &progress);
  EXPECT_EQ(first.samples, 12U);
  EXPECT_EQ(progress, (std::vector<std::size_t>{8, 12}));  // after each batch of 8
  const Validation v = validation(trainer);
  EXPECT_GT(v.loss, 0);
  for (const double ap : v.ap) EXPECT_TRUE(ap >= 0 && ap <= 1) << ap;
  const Validation again = validation(trainer);
  EXPECT_EQ(again.loss, v.loss);
  EXPECT_EQ(again.ap, v.ap);

  Trainer same_seed(config, 11, 1);
  EXPECT_EQ(epoch(same_seed).mean_loss, first.mean_loss);
  EXPECT_EQ(validation(same_seed).loss, v.loss);
  Trainer other_seed(config, 12, 1);
  EXPECT_NE(epoch(other_seed).mean_loss, first.mean_loss);
}

TEST_F(TrainModelTest, PredictWritesOneDistributionPerStepForEverySample) {
  training::TrainOptions o = options(dir_ / "model");
  o.epochs = 1;
  training::train_model(o);
  training::PredictOptions p;
  p.model = dir_ / "model";
  p.dataset = data_.path();
  p.split = "val";
  p.out = dir_ / "preds.bin";
  EXPECT_EQ(training::predict_dataset(p), 4U);
  const Predictions predictions = read_predictions(dir_ / "preds.bin");  // checks every row is a distribution
  EXPECT_EQ(predictions.size(), 4U);
  EXPECT_EQ(predictions.header.split, "val");
  EXPECT_EQ(predictions.header.source, "model:tiny+calibration");
  EXPECT_EQ(predictions.positions.back(), 3U);

  // --no-calibration: the network's plain softmax, the bytes predict wrote before calibrations existed.
  p.calibration = CalibrationUse::off;
  p.out = dir_ / "plain.bin";
  training::predict_dataset(p);
  const Predictions plain = read_predictions(p.out);
  EXPECT_EQ(plain.header.source, "model:tiny");
  const data::DatasetReader dataset(data_.path());
  MapCache maps(dataset);
  LoaderOptions loader_options;
  BatchLoader loader(dataset, "val", tiny().raster_spec(), {0, 1, 2, 3}, loader_options, maps);
  const std::optional<Batch> batch = loader.next();
  ASSERT_TRUE(batch.has_value());
  ActionNet reference(tiny());
  load_weights(reference, ModelFolder(dir_ / "model").weights_file());
  const torch::Tensor input = torch::from_blob(const_cast<float*>(batch->inputs.data()),  // NOLINT: read only
                                               {4, 5, 7, 16, 16}, torch::kFloat32);
  const torch::Tensor expected = torch::softmax(eval_output(reference, input), -1).contiguous();
  ASSERT_EQ(plain.probabilities.size(), static_cast<std::size_t>(expected.numel()));
  EXPECT_TRUE(std::equal(plain.probabilities.begin(), plain.probabilities.end(), expected.data_ptr<float>()));
  EXPECT_NE(plain.probabilities, predictions.probabilities);  // the calibration changed them
}

// Mean probability of `action` over every (sample, step) pair.
double mean_probability(const Predictions& p, data::Action action) {
  double sum = 0;
  for (std::size_t i = static_cast<std::size_t>(action); i < p.probabilities.size(); i += data::action_count)
    sum += p.probabilities[i];
  return sum / static_cast<double>(p.probabilities.size() / data::action_count);
}

TEST_F(TrainModelTest, TrainingEndsWithACalibrationAndARefitFollowsTheLabelsOfItsSplit) {
  training::TrainOptions o = options(dir_ / "model");
  o.epochs = 1;
  const training::TrainResult trained = training::train_model(o);
  ASSERT_TRUE(trained.calibration.has_value());
  EXPECT_EQ(trained.calibration->record.split, "val");
  EXPECT_EQ(trained.calibration->record.samples, 4U);  // every validation sample
  EXPECT_EQ(trained.calibration->record.pairs, 120U);
  EXPECT_LE(trained.calibration->record.nll_after, trained.calibration->record.nll_before);
  const ModelFolder folder(dir_ / "model");
  EXPECT_EQ(read_calibration(folder.calibration_file()).calibration, trained.calibration->record.calibration);
  EXPECT_EQ(nlohmann::json::parse(read_file(folder.record_file())).at("files").size(), 3U);

  const data::DatasetReader dataset(data_.path());
  const auto predict = [&](CalibrationUse use) {
    return training::predict_split(folder.root(), dataset, "changes", 1, 64, {}, use);
  };
  const Predictions plain = predict(CalibrationUse::off);
  // Fitted where every future is cruise, the model says cruise more; where every future is a lane change left,
  // it says ll more: the fit follows the labels, not the class order.
  training::CalibrateOptions calibrate;
  calibrate.model = folder.root();
  calibrate.dataset = data_.path();
  calibrate.split = "cruise";
  const training::CalibrateResult on_cruise = training::calibrate_model(calibrate);
  EXPECT_FALSE(on_cruise.hashes_recorded_now);
  const auto& cruise_bias = on_cruise.record.calibration.bias;
  EXPECT_EQ(std::max_element(cruise_bias.begin(), cruise_bias.end()) - cruise_bias.begin(), 0);
  EXPECT_GT(mean_probability(predict(CalibrationUse::apply), data::Action::cruise),
            mean_probability(plain, data::Action::cruise) + 0.05);
  calibrate.split = "changes";
  const training::CalibrateResult on_changes = training::calibrate_model(calibrate);
  const auto& changes_bias = on_changes.record.calibration.bias;
  EXPECT_EQ(std::max_element(changes_bias.begin(), changes_bias.end()) - changes_bias.begin(), 3);
  const Predictions calibrated = predict(CalibrationUse::apply);
  EXPECT_GT(mean_probability(calibrated, data::Action::change_left),
            mean_probability(plain, data::Action::change_left) + 0.05);
  EXPECT_LT(mean_probability(calibrated, data::Action::cruise), mean_probability(plain, data::Action::cruise));
  EXPECT_EQ(predict(CalibrationUse::off).probabilities, plain.probabilities);  // off is off

  // Another epoch replaces the weights: the old calibration goes, a new one is fitted on val at the end.
  training::TrainOptions more = o;
  more.resume = true;
  more.epochs = 2;
  const training::TrainResult resumed = training::train_model(more);
  ASSERT_TRUE(resumed.calibration.has_value());
  EXPECT_EQ(read_calibration(folder.calibration_file()).split, "val");
  EXPECT_NO_THROW(Network::load(folder.root(), 1));
}

}  // namespace
}  // namespace actseq::predictor
