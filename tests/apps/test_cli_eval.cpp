// actseq baseline | eval end to end through the built binary, on a tiny dataset whose nearest neighbours are known;
// eval --model (run by actseq-torch) with a tiny network trained here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "actseq/map/readers.hpp"
#include "actseq/test/map_builders.hpp"
#include "actseq/test/prediction_samples.hpp"
#include "actseq/test/tiny_model.hpp"
#include "cli_runner.hpp"

namespace actseq::test {
namespace {

namespace fs = std::filesystem;
using data::Action;

class CliEval : public ::testing::Test {
 protected:
  void SetUp() override {
    // Train: 0.5 m/step cruising, 1.0 m/step turning left. Test: 0.6 (cruise) and 1.1 m/step (turning left), with
    // SUMO truth that differs on the second (a lane change the labeler missed).
    std::vector<data::Sample> test = {straight_target("test", 5, 0.6, 0.4, future_with(Action::cruise, 0, 0)),
                                      straight_target("test", 6, 1.1, 2.0, future_with(Action::turn_left, 0, 30))};
    test[0].truth_labels = test[0].future_labels;
    test[1].truth_labels = future_with(Action::change_left, 0, 30);
    write_prediction_dataset(ds(), {{"train",
                                     {straight_target("train", 1, 0.5, 0.0, future_with(Action::cruise, 0, 0)),
                                      straight_target("train", 2, 1.0, 1.0, future_with(Action::turn_left, 0, 30))}},
                                    {"test", test}});
  }
  fs::path ds() const { return dir_ / "ds"; }
  std::string at(const std::string& name) const {  // quoted for the shell; append: GCC 12's false -Wrestrict
    std::string quoted = "'";
    quoted.append((dir_ / name).string()).append("'");
    return quoted;
  }
  ScratchDir dir_{"cli_eval"};
};

nlohmann::json metrics(const fs::path& out) { return nlohmann::json::parse(slurp(out / "metrics.json")); }

TEST_F(CliEval, BaselinePredictionsFileThenEval) {
  const std::string data = "--data '" + ds().string() + "' --train '" + ds().string() + "'";
  const CliResult b = run_actseq("baseline --baseline knn --k 1 " + data + " --split test --out " + at("knn.bin"));
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.out.find("knn-1 predictions of 2 samples"), std::string::npos) << b.out;

  const CliResult e =
      run_actseq("eval --data '" + ds().string() + "' --predictions " + at("knn.bin") + " --out " + at("eval"));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.out.find("knn-1 on test (2 samples, auto truth): mAP 100.0 %, top-1 100.0 %"), std::string::npos)
      << e.out;
  const nlohmann::json m = metrics(dir_ / "eval");
  for (const char* key : {"mean_ap", "ap", "top1", "top2", "top3", "per_sequence", "ece"})
    EXPECT_TRUE(m.contains(key)) << key;
  EXPECT_EQ(m["ap"].size(), 5u);
  EXPECT_DOUBLE_EQ(m["per_sequence"]["tl"]["top1"].get<double>(), 1.0);
  EXPECT_TRUE(fs::exists(dir_ / "eval/report.md"));
  EXPECT_EQ(png_size(dir_ / "eval/pr_curves.png").first, 720u);

  // Against SUMO truth the same predictions miss the lane change.
  const CliResult sumo = run_actseq("eval --data '" + ds().string() + "' --predictions " + at("knn.bin") +
                                    " --truth sumo --out " + at("eval-sumo"));
  ASSERT_EQ(sumo.exit_code, 0) << sumo.err;
  const nlohmann::json s = metrics(dir_ / "eval-sumo");
  EXPECT_LT(s["mean_ap"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(s["per_sequence"]["ll"]["top1"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(s["top1"].get<double>(), 0.5);
}

TEST_F(CliEval, BaselineRunInsideEvalKeepsItsPredictions) {
  const CliResult e = run_actseq("eval --data '" + ds().string() + "' --baseline random --train '" + ds().string() +
                                 "' --out " + at("random"));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_TRUE(fs::exists(dir_ / "random/predictions.bin"));
  EXPECT_EQ(metrics(dir_ / "random")["source"], "random");
  EXPECT_DOUBLE_EQ(metrics(dir_ / "random")["ap"]["tl"].get<double>(), 0.5);  // one of two test samples turns
}

TEST_F(CliEval, MapHeuristicReadsTheDatasetsMapAndNeedsNoTraining) {
  // three_lane_corridor (map_builders.hpp) as the dataset's map: a car on the middle lane moving left at 1.5 m/s,
  // 0.5 m left of its centre, reaches the left lane's centre in 2 s; its labels say exactly that. A second car keeps
  // its lane.
  std::vector<Action> labels = future_with(Action::change_left, 0, 20);
  write_prediction_dataset(dir_ / "corridor",
                           {{"test",
                             {moving_target(1, 50, 4.0, 10, 1.5, labels),
                              moving_target(2, 60, 0, 10, 0, future_with(Action::cruise, 0, 0))}}},
                           map::format_argoverse1_xml(three_lane_corridor()));
  const CliResult e = run_actseq("eval --data " + at("corridor") + " --baseline map --out " + at("map"));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const nlohmann::json m = metrics(dir_ / "map");
  EXPECT_EQ(m["source"], "map");
  EXPECT_DOUBLE_EQ(m["mean_ap"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(m["per_sequence"]["ll,c"]["top1"].get<double>(), 1.0);
  const CliResult r = run_actseq("eval --data " + at("corridor") + " --baseline map --train " + at("corridor") +
                                 " --out " + at("map2"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--baseline map learns nothing"), std::string::npos) << r.err;
}

TEST_F(CliEval, WrongUseIsOneLineAndExitTwo) {
  const std::string data = "--data '" + ds().string() + "'";
  CliResult r = run_actseq("eval " + data + " --out " + at("x"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("give exactly one of --predictions FILE, --baseline knn|random|map or --model MODEL_DIR"),
            std::string::npos)
      << r.err;
  r = run_actseq("eval " + data + " --baseline knn --out " + at("x"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--baseline knn needs --train"), std::string::npos) << r.err;
  r = run_actseq("baseline --baseline random --k 5 " + data + " --train '" + ds().string() + "' --out " + at("r.bin"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--k is for --baseline knn"), std::string::npos) << r.err;
  // Predictions of the training split given for the test split.
  ASSERT_EQ(run_actseq("baseline --baseline random " + data + " --train '" + ds().string() + "' --split train --out " +
                       at("train.bin"))
                .exit_code,
            0);
  // A --train that no baseline reads is refused, not ignored.
  r = run_actseq("eval " + data + " --predictions " + at("train.bin") + " --train '" + ds().string() + "' --out " +
                 at("x"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--train is for --baseline knn|random"), std::string::npos) << r.err;
  r = run_actseq("eval " + data + " --predictions " + at("train.bin") + " --out " + at("x"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("of split 'train', not 'test'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err_lines().size(), 1u);
  EXPECT_FALSE(fs::exists(dir_ / "x"));
  // A damaged predictions file: exit 3, the file named.
  std::string bytes = slurp(dir_ / "train.bin");
  bytes.resize(bytes.size() - 9);
  { std::ofstream(dir_ / "cut.bin", std::ios::binary) << bytes; }
  r = run_actseq("eval " + data + " --split train --predictions " + at("cut.bin") + " --out " + at("x"));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("cut.bin"), std::string::npos) << r.err;
}

#ifdef ACTSEQ_TEST_TORCH_BINARY  // eval --model: the light actseq hands it to actseq-torch
// The tests' tiny network (actseq/test/tiny_model.hpp), sized to train on these 16 samples in about a second.
const std::string kTinyConfig = test::tiny_model_config(
    R"({"batch_size": 8, "epochs": 1, "epoch_samples": 16, "learning_rate": 0.001, "loader_workers": 1})");

TEST_F(CliEval, ModelPredictsInsideEvalAsPredictThenEvalDoes) {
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
  write_prediction_dataset(dir_ / "corridor", {{"train", train}, {"val", val}, {"test", test}},
                           map::format_argoverse1_xml(three_lane_corridor()));
  std::ofstream(dir_ / "tiny.json") << kTinyConfig;
  const std::string data = "--data " + at("corridor");
  const CliResult trained =
      run_actseq("train " + data + " --config " + at("tiny.json") + " --out " + at("model") + " --threads 1");
  ASSERT_EQ(trained.exit_code, 0) << trained.err;

  ASSERT_EQ(run_actseq("predict --model " + at("model") + " " + data + " --threads 1 --out " + at("p.bin")).exit_code,
            0);
  const CliResult from_file = run_actseq("eval " + data + " --predictions " + at("p.bin") + " --out " + at("file"));
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;

  const CliResult from_model =
      run_actseq("eval " + data + " --model " + at("model") + " --threads 1 --out " + at("model-eval"));
  ASSERT_EQ(from_model.exit_code, 0) << from_model.err;
  EXPECT_NE(from_model.err.find("predict: 4/4 samples"), std::string::npos) << from_model.err;
  // train fitted calibration.json, so the model predicts calibrated (--no-calibration: plain softmax).
  EXPECT_EQ(from_model.out.rfind("model:tiny+calibration on test (4 samples, auto truth): mAP ", 0), 0U)
      << from_model.out;
  const nlohmann::json m = metrics(dir_ / "model-eval");
  EXPECT_EQ(m["source"], "model:tiny+calibration");
  EXPECT_TRUE(m["mean_ap"].is_number()) << m.dump();
  // The same probabilities, hence the same numbers, as actseq predict then eval --predictions; kept as a file.
  EXPECT_EQ(m, metrics(dir_ / "file"));
  EXPECT_EQ(slurp(dir_ / "model-eval/predictions.bin"), slurp(dir_ / "p.bin"));

  const CliResult both = run_actseq("eval " + data + " --model " + at("model") + " --baseline map --out " + at("x"));
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_EQ(both.err_lines().size(), 1U) << both.err;
  EXPECT_NE(both.err.find("give exactly one of"), std::string::npos) << both.err;
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}
#endif

}  // namespace
}  // namespace actseq::test
