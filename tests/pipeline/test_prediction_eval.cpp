// The prediction evaluation pipeline: predictions checked against the dataset they claim, the two truths, hand-made
// ordered sequences, and the evaluation folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/pipeline/prediction_eval.hpp"
#include "actseq/test/prediction_samples.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::pipeline {
namespace {

namespace fs = std::filesystem;
using data::Action;
using test::future_with;
using test::straight_target;

template <typename Exception>
std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const Exception& e) {
    return e.what();
  }
  return "(no error of that type)";
}

// Test split: (0) c,ll,c whose SUMO truth is c,ll; (1) tl,c with truth tl,c; (2) cruise with truth c,lr.
std::vector<data::Sample> test_samples() {
  std::vector<data::Sample> s = {straight_target("test-a", 0, 1.0, 0.0, future_with(Action::change_left, 10, 10)),
                                 straight_target("test-a", 1, 1.2, 0.5, future_with(Action::turn_left, 0, 12)),
                                 straight_target("test-b", 2, 0.7, 1.0, future_with(Action::cruise, 0, 0))};
  s[0].truth_labels = future_with(Action::change_left, 10, 20);
  s[1].truth_labels = s[1].future_labels;
  s[2].truth_labels = future_with(Action::change_right, 25, 5);
  return s;
}

std::vector<data::Sample> train_samples() {
  return {straight_target("train", 10, 0.5, 0.0, future_with(Action::cruise, 0, 0)),
          straight_target("train", 11, 1.0, 0.0, future_with(Action::turn_left, 0, 30))};
}

// One-hot predictions of each test sample's automatic labels: right at every step.
predictor::Predictions perfect(const data::DatasetReader& reader, const std::string& split = "test") {
  predictor::Predictions p;
  p.header = {reader.manifest().content_hash, split, "oracle", 30};
  reader.for_each(split, [&](const data::Sample& s) {
    p.positions.push_back(p.positions.size());
    for (const Action a : s.future_labels)
      for (const Action c : data::all_actions) p.probabilities.push_back(a == c ? 1.0f : 0.0f);
  });
  return p;
}

class PredictionEval : public ::testing::Test {
 protected:
  void SetUp() override {
    test::write_prediction_dataset(dir_.path() / "ds", {{"train", train_samples()}, {"test", test_samples()}});
  }
  fs::path ds() const { return dir_.path() / "ds"; }
  test::ScratchDir dir_{"prediction_eval"};
};

TEST_F(PredictionEval, PerfectPredictionsAgainstTheAutomaticLabels) {
  const data::DatasetReader reader(ds());
  const PredictionEvalResult r = evaluate_predictions(reader, perfect(reader), {});
  EXPECT_EQ(r.samples, 3u);
  EXPECT_DOUBLE_EQ(*r.steps.mean_ap, 1.0);
  EXPECT_EQ(r.steps.ap_classes, 3u);  // c, tl, ll occur
  // c,ll,c has three actions: a miss even when every step is right.
  EXPECT_DOUBLE_EQ(r.sequences.total.accuracy(1), 2.0 / 3);
  EXPECT_DOUBLE_EQ(r.sequences.per_sequence.at("tl,c").accuracy(1), 1.0);
  EXPECT_DOUBLE_EQ(r.sequences.per_sequence.at("c,ll,c").accuracy(3), 0.0);

  const nlohmann::json j = metrics_json(r, reader, {});
  for (const char* key : {"mean_ap", "ap", "top1", "top2", "top3", "per_sequence", "ece", "mean_ece"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* code : {"c", "tl", "tr", "ll", "lr"}) {
    EXPECT_TRUE(j["ap"].contains(code)) << code;
    EXPECT_TRUE(j["ece"].contains(code)) << code;
  }
  EXPECT_TRUE(j["ap"]["tr"].is_null());  // never in the truth
  EXPECT_EQ(j["per_sequence"]["c"]["count"], 1);
  EXPECT_EQ(j["truth"], "auto");
}

TEST_F(PredictionEval, SumoTruthScoresWhereTheLabelsDiffer) {
  const data::DatasetReader reader(ds());
  PredictionEvalOptions sumo;
  sumo.truth = EvalTruth::sumo;
  const PredictionEvalResult r = evaluate_predictions(reader, perfect(reader), sumo);
  // The labeler missed steps 20-29 of sample 0's change and all of sample 2's: lr now occurs, never predicted.
  EXPECT_EQ(r.steps.ap_classes, 4u);
  EXPECT_LT(*r.steps.mean_ap, 0.9);
  EXPECT_EQ(r.sequences.per_sequence.count("c,ll"), 1u);
  EXPECT_EQ(r.sequences.per_sequence.count("c,ll,c"), 0u);
  EXPECT_DOUBLE_EQ(r.sequences.per_sequence.at("c,lr").accuracy(3), 0.0);
  EXPECT_EQ(metrics_json(r, reader, sumo)["truth"], "sumo");

  // A dataset without SUMO truth: an error, not automatic labels in disguise.
  test::write_prediction_dataset(dir_.path() / "plain",
                                 {{"test", {straight_target("p", 1, 1.0, 0.0, future_with(Action::cruise, 0, 0))}}});
  const data::DatasetReader plain(dir_.path() / "plain");
  EXPECT_NE(error_of<ConfigError>([&] {
              evaluate_predictions(plain, perfect(plain), sumo);
            }).find("has no SUMO truth labels"),
            std::string::npos);
}

TEST_F(PredictionEval, TheThreeActionDecoderAddsRowsAndHitsCruiseChangeCruise) {
  const data::DatasetReader reader(ds());
  PredictionEvalOptions three;
  three.sequence_actions = 3;
  const PredictionEvalResult r = evaluate_predictions(reader, perfect(reader), three);
  // The headline stays the paper's decoder: c,ll,c is a miss there.
  EXPECT_DOUBLE_EQ(r.sequences.total.accuracy(1), 2.0 / 3);
  ASSERT_TRUE(r.sequences_three_actions);
  EXPECT_DOUBLE_EQ(r.sequences_three_actions->total.accuracy(1), 1.0);
  EXPECT_DOUBLE_EQ(r.sequences_three_actions->per_sequence.at("c,ll,c").accuracy(1), 1.0);
  // Samples with a maneuver: c,ll,c and tl,c (not the cruise one); the paper's decoder hits only tl,c.
  EXPECT_EQ(r.sequences.maneuvers.count, 2u);
  EXPECT_DOUBLE_EQ(r.sequences.maneuvers.accuracy(1), 0.5);
  EXPECT_DOUBLE_EQ(r.sequences_three_actions->maneuvers.accuracy(1), 1.0);
  const nlohmann::json j = metrics_json(r, reader, three);
  EXPECT_EQ(j["sequence_actions"], 3);
  EXPECT_DOUBLE_EQ(j["three_action_decoder"]["top1"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["maneuvers"]["top1"].get<double>(), 0.5);
  // Without the option there are no extra rows.
  const PredictionEvalResult paper = evaluate_predictions(reader, perfect(reader), {});
  EXPECT_FALSE(paper.sequences_three_actions);
  EXPECT_FALSE(metrics_json(paper, reader, {}).contains("three_action_decoder"));
}

TEST_F(PredictionEval, TheBootstrapResamplesVehiclesAndIsWrittenOnlyWhenAsked) {
  const data::DatasetReader reader(ds());
  PredictionEvalOptions spread;
  spread.bootstrap = 200;
  const PredictionEvalResult r = evaluate_predictions(reader, perfect(reader), spread);
  ASSERT_TRUE(r.spread);
  EXPECT_EQ(r.spread->groups, 3u);  // test-a/0, test-a/1, test-b/2
  EXPECT_EQ(r.spread->resamples, 200u);
  // Perfect predictions: AP 1 in every resample that has the class; top-1 varies with how often c,ll,c is drawn.
  ASSERT_TRUE(r.spread->mean_ap);
  EXPECT_DOUBLE_EQ(r.spread->mean_ap->low, 1.0);
  ASSERT_TRUE(r.spread->top1);
  EXPECT_LT(r.spread->top1->low, 2.0 / 3);
  EXPECT_DOUBLE_EQ(r.spread->top1->high, 1.0);
  const nlohmann::json j = metrics_json(r, reader, spread);
  EXPECT_EQ(j["bootstrap"]["vehicles"], 3);
  EXPECT_EQ(j["bootstrap"]["mean_ap"].size(), 2u);
  EXPECT_FALSE(metrics_json(evaluate_predictions(reader, perfect(reader), {}), reader, {}).contains("bootstrap"));
}

TEST_F(PredictionEval, DecoderLengthAndResampleCountAreChecked) {
  const data::DatasetReader reader(ds());
  PredictionEvalOptions bad;
  bad.sequence_actions = 4;
  EXPECT_NE(error_of<ConfigError>([&] { bad.validate(); }).find("--sequence-actions 4"), std::string::npos);
  bad.sequence_actions = 2;
  bad.bootstrap = 1;
  EXPECT_NE(error_of<ConfigError>([&] { bad.validate(); }).find("--bootstrap 1"), std::string::npos);
}

TEST_F(PredictionEval, PredictionsOfAnotherDatasetSplitOrSizeAreRefused) {
  const data::DatasetReader reader(ds());
  predictor::Predictions p = perfect(reader);
  p.header.dataset_content_hash ^= 1;
  EXPECT_NE(error_of<ConfigError>([&] { evaluate_predictions(reader, p, {}); }).find("predict on this dataset again"),
            std::string::npos);
  p = perfect(reader, "train");
  PredictionEvalOptions on_train;
  EXPECT_NE(
      error_of<ConfigError>([&] { evaluate_predictions(reader, p, on_train); }).find("of split 'train', not 'test'"),
      std::string::npos);
  p = perfect(reader);
  p.positions.pop_back();
  p.probabilities.resize(2 * 150);
  EXPECT_NE(error_of<ConfigError>([&] { evaluate_predictions(reader, p, {}); }).find("cover 2 samples"),
            std::string::npos);
}

TEST_F(PredictionEval, HandMadeOrderedSequencesAreScoredInsteadOfTheLabels) {
  const data::DatasetReader reader(ds());
  write_file_atomically(dir_ / "ordered.csv",
                        "SAMPLE_ID,ORDERED\ntest-a/car-0@10.000,c;ll\n\ntest-b/car-2@12.000, c \n");
  PredictionEvalOptions options;
  options.ordered_truth = dir_ / "ordered.csv";
  const PredictionEvalResult r = evaluate_predictions(reader, perfect(reader), options);
  EXPECT_EQ(r.sequences_scored, 2u);
  EXPECT_EQ(r.sequences.total.count, 2u);
  // Sample 0 is predicted c,ll,c: every one- or two-block candidate scores 0, so its top 3 are the first in class
  // order (c; c,tl; c,tr) and the annotated c,ll is missed. Sample 2's c is found.
  EXPECT_DOUBLE_EQ(r.sequences.per_sequence.at("c,ll").accuracy(3), 0.0);
  EXPECT_DOUBLE_EQ(r.sequences.per_sequence.at("c").accuracy(1), 1.0);
  EXPECT_EQ(r.steps.pairs, 90u);  // AP still over every sample

  const auto error_for = [&](const std::string& csv) {
    write_file_atomically(dir_ / "bad.csv", csv);
    options.ordered_truth = dir_ / "bad.csv";
    return error_of<InputError>([&] { evaluate_predictions(reader, perfect(reader), options); });
  };
  EXPECT_NE(
      error_for("test-a/car-0@10.000,c;xx\n").find("bad.csv:1: sample 'test-a/car-0@10.000': 'xx' is not an action"),
      std::string::npos);
  EXPECT_NE(error_for("sample_id,ordered\ntest-a/car-0@10.000,c;c\n").find("bad.csv:2:"), std::string::npos);
  EXPECT_NE(error_for("a,c\na,tl\n").find("bad.csv:2: sample 'a' is given twice"), std::string::npos);
  EXPECT_NE(error_for("just one field\n").find("no comma"), std::string::npos);
  EXPECT_NE(error_for("nowhere/car@1.000,c\n").find("'nowhere/car@1.000' is not in split 'test'"), std::string::npos);
  // A file with a header (or nothing) and no sample would score top-N on no sample: 0 %.
  EXPECT_NE(error_for("sample_id,ordered\n\n").find("bad.csv: no sample"), std::string::npos);
  EXPECT_NE(error_for("").find("bad.csv: no sample"), std::string::npos);
}

TEST(PredictionEvalMaps, AMapPrefixScoresOnlyThoseSamples) {
  // Sample 1 (tl,c) is of map "irregular-seed-3.net.xml"; predictions are right for it and wrong for the others.
  test::ScratchDir dir("prediction_eval_maps");
  std::vector<data::Sample> test = test_samples();
  test[1].map_key = "irregular-seed-3.net.xml";
  test::write_prediction_dataset(dir.path() / "ds", {{"train", train_samples()}, {"test", test}});
  const data::DatasetReader reader(dir.path() / "ds");
  predictor::Predictions p = perfect(reader);
  for (std::size_t i : {0U, 2U}) {  // say "turn right" at every step of samples 0 and 2
    for (std::size_t k = 0; k < 30 * 5; ++k) p.probabilities[i * 150 + k] = k % 5 == 2 ? 1.0f : 0.0f;
  }
  PredictionEvalOptions only;
  only.map_prefix = "irregular-";
  const PredictionEvalResult r = evaluate_predictions(reader, p, only);
  EXPECT_EQ(r.samples, 1u);
  EXPECT_EQ(r.steps.pairs, 30u);
  EXPECT_DOUBLE_EQ(*r.steps.mean_ap, 1.0);
  EXPECT_DOUBLE_EQ(r.sequences.total.accuracy(1), 1.0);
  EXPECT_EQ(metrics_json(r, reader, only).at("map_prefix"), "irregular-");
  const PredictionEvalResult all = evaluate_predictions(reader, p, {});
  EXPECT_EQ(all.samples, 3u);
  EXPECT_LT(*all.steps.mean_ap, 0.9);
  EXPECT_DOUBLE_EQ(all.sequences.total.accuracy(1), 1.0 / 3);

  only.map_prefix = "arterial-";
  EXPECT_NE(error_of<ConfigError>([&] { evaluate_predictions(reader, p, only); }).find("arterial-"), std::string::npos);
}

TEST_F(PredictionEval, SamplesCsvListsEachSamplesTruthTopThreeAndTheRankThatHit) {
  const data::DatasetReader reader(ds());
  const predictor::Predictions p = perfect(reader);
  write_prediction_eval(evaluate_predictions(reader, p, {}), reader, {}, dir_ / "eval", nullptr);
  std::istringstream lines(read_file(dir_ / "eval" / "samples.csv"));
  std::vector<std::string> rows;
  for (std::string line; std::getline(lines, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], "position,sample_id,truth,top1,top2,top3,hit_rank");
  // c,ll,c has three actions: never proposed, a miss at every rank; tl,c is predicted first.
  EXPECT_TRUE(rows[1].starts_with("0,")) << rows[1];
  EXPECT_NE(rows[1].find(",\"c,ll,c\","), std::string::npos) << rows[1];
  EXPECT_TRUE(rows[1].ends_with(",0")) << rows[1];
  EXPECT_NE(rows[2].find(",\"tl,c\",\"tl,c\","), std::string::npos) << rows[2];
  EXPECT_TRUE(rows[2].ends_with(",1")) << rows[2];
}

TEST_F(PredictionEval, TheEvaluationFolderReplacesAnOlderOne) {
  const data::DatasetReader reader(ds());
  const fs::path out = dir_ / "eval";
  fs::create_directories(out);
  write_file_atomically(out / "stale.txt", "from an older evaluation");
  const predictor::Predictions p = run_baseline({BaselineSpec::Kind::knn, 1, ds(), "train"}, reader, "test", 1);
  EXPECT_EQ(p.header.source, "knn-1");
  write_prediction_eval(evaluate_predictions(reader, p, {}), reader, {}, out, &p);
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  for (const char* file : {"metrics.json", "report.md", "sequences.csv", "samples.csv", "pr_curves.png",
                           "pr_curves.csv", "reliability.png", "calibration.csv", "confusion_top1.png",
                           "confusion_top1.csv", "confusion_top2.png", "confusion_top2.csv", "predictions.bin"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  EXPECT_EQ(predictor::read_predictions(out / "predictions.bin").probabilities, p.probabilities);
  const std::string report = read_file(out / "report.md");
  EXPECT_NE(report.find("| knn-1 |"), std::string::npos);
  EXPECT_NE(report.find("| total | 3 |"), std::string::npos);
}

// run_prediction_eval: each source alternative gives what the steps it stands for give.
TEST_F(PredictionEval, OneRequestForEachSourceOfPredictions) {
  const data::DatasetReader reader(ds());
  predictor::write_predictions(perfect(reader), dir_ / "perfect.bin");
  PredictionEvalRequest request;
  request.dataset = ds();
  request.out = dir_ / "from_file";
  request.source = PredictionsFile{dir_ / "perfect.bin"};
  const PredictionEvalResult from_file = run_prediction_eval(request);
  EXPECT_EQ(from_file.source, "oracle");
  EXPECT_EQ(read_file(request.out / "metrics.json"),
            metrics_json(evaluate_predictions(reader, perfect(reader), {}), reader, {}).dump(2) + "\n");
  EXPECT_FALSE(fs::exists(request.out / "predictions.bin"));  // read, not made

  request.out = dir_ / "from_baseline";
  request.source = BaselineSpec{BaselineSpec::Kind::knn, 1, ds(), "train"};
  EXPECT_EQ(run_prediction_eval(request).source, "knn-1");
  EXPECT_TRUE(fs::exists(request.out / "predictions.bin"));

  // A model is predicted by the predictor the caller passes (training's network), with the request's split.
  request.out = dir_ / "from_model";
  request.source = TrainedModel{dir_ / "model"};
  fs::create_directories(dir_ / "model");
  std::vector<std::string> asked;
  const ModelPredictor oracle = [&](const fs::path& model, const data::DatasetReader& dataset, const std::string& split,
                                    unsigned) {
    asked.push_back(model.filename().string() + " " + split);
    return perfect(dataset, split);
  };
  EXPECT_EQ(run_prediction_eval(request, oracle).source, "oracle");
  EXPECT_EQ(asked, std::vector<std::string>{"model test"});
  EXPECT_TRUE(fs::exists(request.out / "predictions.bin"));
  EXPECT_THROW(run_prediction_eval(request), InternalError);  // a model source needs a model predictor
}

TEST_F(PredictionEval, ARequestIsCheckedBeforeAnyWork) {
  PredictionEvalRequest request;
  request.dataset = ds();
  request.source = BaselineSpec{BaselineSpec::Kind::map, std::nullopt, ds(), "train"};
  request.out = dir_ / "eval";
  EXPECT_NE(error_of<ConfigError>([&] { run_prediction_eval(request); }).find("--baseline map learns nothing"),
            std::string::npos);
  request.source = BaselineSpec{BaselineSpec::Kind::random, 5, ds(), "train"};
  EXPECT_NE(error_of<ConfigError>([&] { run_prediction_eval(request); }).find("--k is for --baseline knn"),
            std::string::npos);
  request.source = BaselineSpec{BaselineSpec::Kind::knn, 1, ds(), "train"};
  request.out = ds() / "eval";  // inside an input: nothing may be written
  EXPECT_NE(error_of<ConfigError>([&] { run_prediction_eval(request); }).find("--out"), std::string::npos);
  EXPECT_FALSE(fs::exists(ds() / "eval"));
}

}  // namespace
}  // namespace actseq::pipeline
