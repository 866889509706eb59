// actseq replay end to end in SUMO (labelled sumo): a short intersection run with a tiny random network writes
// metrics.json, report.md, predictions.csv and the video (MP4 or PNG frames), and refuses an output over its input.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/model_files.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/replay/replay.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "actseq/test/tiny_model.hpp"

namespace actseq::replay {
namespace {

namespace fs = std::filesystem;

const std::string kTinyConfig = test::tiny_model_config();

class ReplaySumo : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(root_ / "model");
    const predictor::ModelConfig config = predictor::parse_model_config(kTinyConfig, "tiny");
    torch::manual_seed(3);
    predictor::ActionNet net(config);
    predictor::save_weights(net, model_.weights_file());
    model_.write_config(config);
    model_.write_record("{}");  // the content hashes every reader of a model folder checks
  }
  // What the command passes: the network of the model folder.
  static std::unique_ptr<predictor::BatchPredictor> load_network(const fs::path& model, unsigned threads) {
    return std::make_unique<predictor::Network>(predictor::Network::load(model, threads));
  }
  test::ScratchDir root_{"replay_sumo"};
  const predictor::ModelFolder model_{root_ / "model"};
};

TEST_F(ReplaySumo, AShortIntersectionRunWritesScoresReportPredictionsAndVideo) {
  ReplayOptions o;
  o.scenario = fs::path(ACTSEQ_SCENARIO_DIR) / "intersection4.json";
  o.model = root_ / "model";
  o.load_model = load_network;
  o.ego = EgoSelection::parse("none");
  o.duration_s = 25;
  o.threads = 1;
  o.out = root_ / "out";
  std::size_t progress_calls = 0;
  o.progress = [&](const ReplayProgress&) { ++progress_calls; };
  const ReplaySummary s = run_replay(o);
  EXPECT_GT(s.predictions, 0u);
  EXPECT_GT(s.real_time_factor, 0);
  EXPECT_GT(progress_calls, 20u);
  ASSERT_TRUE(fs::is_regular_file(o.out / "metrics.json"));
  ASSERT_TRUE(fs::is_regular_file(o.out / "report.md"));
  ASSERT_TRUE(fs::is_regular_file(o.out / "predictions.csv"));
  EXPECT_TRUE(fs::exists(s.video));
  EXPECT_GT(fs::file_size(o.out / "still.png"), 1000u);  // a frame for reports that cannot show the video
  const nlohmann::json m = nlohmann::json::parse(read_file(o.out / "metrics.json"));
  EXPECT_EQ(m["counts"]["predictions"].get<std::size_t>(), s.predictions);
  EXPECT_GT(m["sumo_truth"]["pairs"].get<std::size_t>(), 0u);
  EXPECT_TRUE(m["sumo_truth"]["by_lead"].contains("2-3 s"));
  EXPECT_GT(m["speed"]["real_time_factor"].get<double>(), 0);
  EXPECT_NE(read_file(o.out / "report.md").find("Anticipation"), std::string::npos);
  const std::string csv = read_file(o.out / "predictions.csv");
  EXPECT_EQ(csv.rfind("VEHICLE,MADE_AT,ROUND,SEQUENCE,c1,tl1,tr1,ll1,lr1,c2,", 0), 0u);
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), s.predictions + 1);
}

TEST_F(ReplaySumo, AnOutputFolderThatHoldsTheModelIsRefusedBeforeSumoStarts) {
  ReplayOptions o;
  o.scenario = fs::path(ACTSEQ_SCENARIO_DIR) / "intersection4.json";
  o.model = root_ / "model";
  o.load_model = load_network;
  o.out = root_;
  EXPECT_THROW(run_replay(o), ConfigError);
  EXPECT_TRUE(fs::is_regular_file(model_.weights_file()));
}

}  // namespace
}  // namespace actseq::replay
