// actseq replay end to end in SUMO (labelled sumo): a short intersection run with a tiny random network writes
// metrics.json, report.md, predictions.csv and the video (MP4 or PNG frames), and refuses an output over its input;
// a network that draws traffic lights sees in the replay the lights a dataset sample of the same window shows.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/signals.hpp"
#include "actseq/pipeline/dataset_build.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/model_files.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/replay/replay.hpp"
#include "actseq/replay/replay_online.hpp"
#include "actseq/sim/libsumo_simulator.hpp"
#include "actseq/sim/run.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/sim/scenario_build.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "actseq/test/tiny_model.hpp"
#include "raster_capture.hpp"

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

// tests/fixtures/signals/one_signal.json: one signalised crossing C (netconvert's static program, 10 s green and
// 3 s amber per approach) and a priority merge P, so the lights change several times in 30 s.
//
//         N             Q
//         |             |
//   W --> C ----------> P --> E
//         |
//         S
TEST(ReplaySumoSignals, EachRasterIsTheDatasetSamplesDrawingWithTheLightsTheSameRunRecords) {
  const test::ScratchDir dir("replay_sumo_signals");
  const sim::Scenario scenario = sim::read_scenario(fs::path(TEST_DATA_DIR) / "signals" / "one_signal.json");
  constexpr double kDuration_s = 30;
  predictor::RasterSpec spec;
  spec.resolution_px = 32;
  spec.lane_layers.traffic_lights = true;

  // The replay, as run_replay runs it (no ego: every vehicle predicted every 0.5 s).
  const sim::PreparedScenario prepared =
      sim::prepare_scenario(scenario, scenario.seed, kDuration_s, dir.path() / "replay");
  test::RasterCapture capture(spec);
  OnlinePredictor predictor(prepared.graph, capture, OnlinePredictorParams{});
  ReplayLoopParams loop;
  loop.ego = EgoSelection::parse("none");
  loop.duration_s = kDuration_s;
  loop.step_s = scenario.step_s;
  loop.noise.driver = scenario.driver_behaviour;
  loop.noise_seed = prepared.draws.noise_seed;
  loop.city = scenario.name;
  loop.frame_every_s = 0;
  const ReplayRecord r = [&] {
    sim::LibsumoSimulator sumo;  // one per process at a time: gone before the dataset's run starts
    sumo.start(prepared.config);
    ReplayRecord record = run_replay_loop(sumo, prepared.graph, loop, predictor);
    sumo.close();
    return record;
  }();

  // The same scenario and seed run as `dataset build --sumo` runs it; its signals.csv as the dataset stores it.
  sim::RunOptions options;
  options.duration_s = kDuration_s;
  options.work_dir = dir.path() / "dataset";
  sim::LibsumoSimulator dataset_sumo;
  const sim::SimulationRun run = sim::run_scenario(scenario, options, dataset_sumo);
  const data::SignalRecord stored = data::parse_signal_record(data::format_signal_record(run.signals), "signals.csv");
  ASSERT_GT(stored.changes.size(), 8U);
  EXPECT_EQ(r.signals, stored);

  // Every window the dataset would sample from this recording: the raster the replay drew is the dataset sample's
  // drawing (draw_sample: sample_signals of the stored record, then render).
  ASSERT_EQ(capture.rasters.size(), r.predictions.size());
  const predictor::MapSignals lights = predictor::resolve_signals(stored, prepared.graph);
  const pipeline::WindowSampler offline(prepared.graph, r.recording, scenario.name, scenario.name,
                                        pipeline::SampleParams{});
  const predictor::Rasterizer rasterizer(spec);
  std::vector<float> drawn(spec.floats_per_sample());
  std::vector<predictor::LaneSignal> signals;
  std::size_t compared = 0;
  std::size_t with_lights = 0;
  std::size_t changing = 0;  // the light changed inside the window: the first and last frames differ
  for (std::size_t i = 0; i < r.predictions.size(); ++i) {
    const OnlinePrediction& p = r.predictions[i];
    std::size_t track = 0;
    while (r.recording.tracks.at(track).id != p.vehicle_id) ++track;
    const pipeline::LabeledWindow window = offline.label(track, p.made_at_s);
    if (window.excluded) continue;  // not a window the dataset samples (coverage or labeler exclusion)
    const data::Sample sample = offline.assemble(window, std::nullopt);
    predictor::sample_signals(sample, lights, 0.1, signals);
    rasterizer.render(sample, &prepared.graph, 0.0, drawn, signals);
    ASSERT_EQ(capture.rasters[i], drawn) << p.vehicle_id << " at " << p.made_at_s << " s";
    ++compared;
    const std::vector<float> first = test::traffic_light_layer(spec, drawn, 0);
    if (std::any_of(first.begin(), first.end(), [](float v) { return v != 0; })) ++with_lights;
    if (first != test::traffic_light_layer(spec, drawn, predictor::raster_frame_count - 1)) ++changing;
  }
  RecordProperty("predictions", static_cast<int>(r.predictions.size()));
  RecordProperty("signal_rows", static_cast<int>(stored.changes.size()));
  RecordProperty("compared", static_cast<int>(compared));
  RecordProperty("with_lights", static_cast<int>(with_lights));
  RecordProperty("changing", static_cast<int>(changing));
  EXPECT_GT(compared, 50U);
  EXPECT_GE(with_lights, 10U);  // the vehicles within 25 m of C
  EXPECT_GT(changing, 0U);
}

}  // namespace
}  // namespace actseq::replay
