// actseq replay's online loop on the FakeSimulator with a tiny random network: predictions never see a sample after
// the time they are made, short histories are skipped and counted, the ego's hook sees its neighbours' latest
// predictions, a network that draws traffic lights sees the live lights as a dataset sample of the window shows them;
// and (labelled sumo) the whole command on a short SUMO scenario writes its files.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/model_files.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/replay/replay.hpp"
#include "actseq/replay/replay_online.hpp"
#include "actseq/replay/replay_scoring.hpp"
#include "actseq/sim/fake_simulator.hpp"
#include "actseq/test/map_builders.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "actseq/test/tiny_model.hpp"
#include "raster_capture.hpp"

namespace actseq::replay {
namespace {

namespace fs = std::filesystem;

const std::string kTinyConfig = test::tiny_model_config(R"({"batch_size": 8, "epochs": 1, "epoch_samples": 8})");

// A model folder with the tiny configuration and random weights (seeded): what a replay loads. Removed at exit.
const fs::path& tiny_model_folder() {
  static const test::ScratchDir dir("replay_network");
  const predictor::ModelFolder folder(dir.path());
  if (fs::exists(folder.weights_file())) return dir.path();
  const predictor::ModelConfig config = predictor::parse_model_config(kTinyConfig, "tiny");
  torch::manual_seed(3);
  predictor::ActionNet net(config);
  predictor::save_weights(net, folder.weights_file());
  folder.write_config(config);
  folder.write_record("{}");  // the content hashes every reader of a model folder checks
  return dir.path();
}

//   y=7.0   a2 ===============> b2 ===============>
//   y=3.5   a1 ===============> b1 ===============>   "mover" changes from a0 to a1 at 3-6 s
//   y=0.0   a0 ===============> b0 ===============>   "late" enters at 5 s
//           x=0               x=100              x=200
struct ScriptOptions {
  std::size_t steps = 100;
  std::optional<std::size_t> perturb_from_step;  // from this step on, every car is 1.5 m further left
};

sim::VehicleState state_at(double x, double y, double lateral_mps, double speed_mps, double shift_m) {
  sim::VehicleState s;
  s.front_m = {x, y + shift_m};
  s.angle_deg = 90;  // heading +x
  s.speed_mps = speed_mps;
  s.lateral_speed_mps = lateral_mps;
  const int lane = static_cast<int>(std::lround(std::clamp(y, 0.0, 7.0) / 3.5));
  s.lane_id = fmt::format("{}{}", x < 100 ? 'a' : 'b', lane);
  return s;
}

std::vector<sim::FakeVehicle> corridor_traffic(const ScriptOptions& o) {
  std::vector<sim::FakeVehicle> cars;
  const auto add = [&](const std::string& id, std::size_t first_step, double x0, double y0, double speed,
                       bool changes_lane) {
    sim::FakeVehicle car;
    car.id = id;
    car.info.length_m = 4.5;
    car.first_step = first_step;
    for (std::size_t k = 0; first_step + k <= o.steps; ++k) {
      const std::size_t step = first_step + k;
      const double t = 0.1 * static_cast<double>(step);
      double y = y0;
      double lateral = 0;
      if (changes_lane && t > 3.0 && t <= 6.0) {
        y = y0 + 3.5 * (t - 3.0) / 3.0;
        lateral = 3.5 / 3.0;
      } else if (changes_lane && t > 6.0) {
        y = y0 + 3.5;
      }
      const double shift = o.perturb_from_step && step >= *o.perturb_from_step ? 1.5 : 0.0;
      car.states.push_back(state_at(x0 + speed * 0.1 * static_cast<double>(k), y, lateral, speed, shift));
    }
    cars.push_back(std::move(car));
  };
  add("ahead", 1, 40, 3.5, 9, false);
  add("mover", 1, 20, 0.0, 10, true);
  add("behind", 1, 5, 7.0, 11, false);
  add("late", 50, 30, 0.0, 8, false);
  return cars;
}

ReplayLoopParams loop_params(double duration_s) {
  ReplayLoopParams p;
  p.ego = EgoSelection::parse("none");
  p.duration_s = duration_s;
  p.noise_seed = 5;
  p.city = "corridor";
  return p;
}

ReplayRecord replay_fake(const ScriptOptions& script, const ReplayLoopParams& params, const StepHook& hook = {},
                         labeler::SmoothingMode smoothing = labeler::SmoothingMode::bidirectional) {
  const map::LaneGraph graph = test::three_lane_corridor();
  static predictor::Network network = predictor::Network::load(tiny_model_folder(), 1);
  OnlinePredictorParams predictor_params;
  predictor_params.sample.input_smoothing = smoothing;
  OnlinePredictor predictor(graph, network, predictor_params);
  sim::FakeSimulator simulator(corridor_traffic(script));
  sim::SimulatorConfig config;
  config.step_length_s = 0.1;
  simulator.start(config);
  return run_replay_loop(simulator, graph, params, predictor, hook);
}

TEST(ReplayCausality, PredictionsBeforeAPerturbationAreBitIdentical) {
  // The recording changes from t = 6.0 s on (every car shifted 1.5 m): predictions made before it must not move,
  // with either smoothing of the inputs.
  ScriptOptions plain;
  ScriptOptions perturbed;
  perturbed.perturb_from_step = 60;
  std::vector<float> first_smoothed;  // one prediction per smoothing: they differ, so the mode reaches the inputs
  for (const labeler::SmoothingMode mode : {labeler::SmoothingMode::bidirectional, labeler::SmoothingMode::causal}) {
    const ReplayRecord a = replay_fake(plain, loop_params(10), {}, mode);
    const ReplayRecord b = replay_fake(perturbed, loop_params(10), {}, mode);
    ASSERT_EQ(a.predictions.size(), b.predictions.size());
    std::size_t before = 0;
    std::size_t changed_after = 0;
    for (std::size_t i = 0; i < a.predictions.size(); ++i) {
      ASSERT_EQ(a.predictions[i].vehicle_id, b.predictions[i].vehicle_id);
      ASSERT_EQ(a.prediction_round_s[i], b.prediction_round_s[i]);
      if (a.prediction_round_s[i] < 6.0 - 1e-6) {
        ++before;
        for (std::size_t k = 0; k < kReplayFutureSteps; ++k)
          for (std::size_t c = 0; c < data::action_count; ++c)
            ASSERT_EQ(a.predictions[i].probabilities[k][c], b.predictions[i].probabilities[k][c])
                << a.predictions[i].vehicle_id << " at " << a.predictions[i].made_at_s;
      } else if (a.predictions[i].probabilities != b.predictions[i].probabilities) {
        ++changed_after;
      }
    }
    EXPECT_GE(before, 20u);
    EXPECT_GT(changed_after, 0u);  // the perturbation reaches the network: the comparison above can fail
    first_smoothed.push_back(a.predictions.front().probabilities[0][0]);
  }
  EXPECT_NE(first_smoothed[0], first_smoothed[1]);
}

TEST(ReplayCausality, AVehicleWithLessThanTwoSecondsIsSkippedAndCounted) {
  ReplayLoopParams params = loop_params(8);
  params.noise.drop_probability = 0;  // exact history lengths
  const ReplayRecord r = replay_fake(ScriptOptions{}, params);
  // Rounds at 0.5, 1.0, 1.5 s for the three cars from the start, 5.0 (its first step), 5.5, 6.0, 6.5 s for "late".
  EXPECT_EQ(r.skips.short_history, 3u * 3u + 4u);
  std::vector<double> late;
  for (const OnlinePrediction& p : r.predictions)
    if (p.vehicle_id == "late") late.push_back(p.made_at_s);
  ASSERT_FALSE(late.empty());
  EXPECT_NEAR(late.front(), 7.0, 1e-6);
  for (const OnlinePrediction& p : r.predictions) EXPECT_GE(p.made_at_s, 2.0 - 1e-6);
}

TEST(ReplayHook, TheEgoSeesItsNeighboursLatestPredictionsEveryStep) {
  ReplayLoopParams params = loop_params(6);
  params.ego = EgoSelection::parse("mover");
  params.radius_m = 30;  // "behind" starts 15 m back and two lanes over, "ahead" 20 m ahead
  std::size_t calls = 0;
  std::set<std::string> seen;
  const StepHook hook = [&](sim::Simulator& simulator, const std::string& ego, double time_s,
                            std::span<const OnlinePrediction> neighbours) {
    ++calls;
    EXPECT_EQ(ego, "mover");
    EXPECT_NEAR(time_s, simulator.time_s(), 1e-9);
    for (const OnlinePrediction& p : neighbours) {
      EXPECT_NE(p.vehicle_id, "mover");
      EXPECT_LE(p.made_at_s, time_s + 1e-9);
      EXPECT_GE(p.made_at_s, time_s - 0.5 - 0.3 - 1e-6);  // the latest round's
      seen.insert(p.vehicle_id);
    }
  };
  const ReplayRecord r = replay_fake(ScriptOptions{}, params, hook);
  EXPECT_EQ(calls, 60u);
  EXPECT_EQ(seen, (std::set<std::string>{"ahead", "behind"}));
  ASSERT_EQ(r.egos.size(), 1u);
  EXPECT_EQ(r.egos[0].id, "mover");
}

TEST(ReplayScoring, TheLaneChangeIsAnEventAndEveryPredictionIsScoredOnItsExistingSteps) {
  const ReplayRecord r = replay_fake(ScriptOptions{}, loop_params(10));
  const ReplayScores s = score_replay(r, test::three_lane_corridor(), pipeline::SampleParams{}.labeler, 1);
  ASSERT_EQ(s.lane_changes.events, 1u);
  EXPECT_EQ(s.maneuvers[0].vehicle_id, "mover");
  EXPECT_NEAR(s.maneuvers[0].start_s, 3.1, 1e-6);
  EXPECT_EQ(s.lane_changes.observed, 1u);  // predicted from 2 s on
  EXPECT_EQ(s.sumo.predictions + s.sumo.without_truth + s.sumo.past_end, r.predictions.size());
  EXPECT_GT(s.sumo.past_end, 0u);       // the round at 10 s has no future step in the run
  EXPECT_GT(s.sumo.missing_steps, 0u);  // the last rounds' futures run past the 10 s
  EXPECT_LT(s.sumo.full_future, s.sumo.predictions);
  EXPECT_GT(s.sumo.steps.pairs, 0u);
}

TEST(ReplaySamples, AnOnlineSampleHasTheInputsOfTheDatasetBuildsSampleOfTheSameWindow) {
  // The mover's window at t0 = 4 s, with its lane change in the future: the dataset build samples it from the whole
  // recording, the replay from the recording up to t0 only.
  const ReplayRecord r = replay_fake(ScriptOptions{}, loop_params(10));
  const map::LaneGraph graph = test::three_lane_corridor();
  const pipeline::SampleParams params;
  std::size_t mover = 0;
  while (r.recording.tracks.at(mover).id != "mover") ++mover;
  double t0 = 0;
  for (const data::TrackSample& s : r.recording.tracks[mover].samples)
    if (s.t_s <= 4.0 + 1e-9) t0 = s.t_s;
  const pipeline::WindowSampler offline(graph, r.recording, "corridor", "corridor", params);
  const pipeline::LabeledWindow window = offline.label(mover, t0);
  ASSERT_FALSE(window.excluded) << *window.excluded;
  ASSERT_TRUE(window.has_maneuver);
  const data::Sample dataset = offline.assemble(window, std::nullopt);

  data::Scene so_far = r.recording;
  for (data::Track& track : so_far.tracks)
    std::erase_if(track.samples, [&](const data::TrackSample& s) { return s.t_s > t0 + 1e-9; });
  const pipeline::WindowSampler online_sampler(graph, so_far, "corridor", "corridor", params);
  OnlineSkips skips;
  const std::optional<data::Sample> online = online_sample(online_sampler, so_far, mover, t0, params.window, skips);
  ASSERT_TRUE(online.has_value());
  EXPECT_EQ(online->target_id, "mover");
  EXPECT_EQ(online->t0_s, dataset.t0_s);
  EXPECT_EQ(online->origin_x_m, dataset.origin_x_m);
  EXPECT_EQ(online->origin_y_m, dataset.origin_y_m);
  EXPECT_EQ(online->target, dataset.target);
  EXPECT_EQ(online->agents, dataset.agents);
  EXPECT_GE(online->agents.size(), 3u);  // the neighbours are in it
}

// 100 m square (the corridor's b lanes are in view from x = 50 m on), 64 px, with the traffic-light layer.
predictor::RasterSpec traffic_light_spec(bool traffic_lights) {
  predictor::RasterSpec spec;
  spec.resolution_px = 64;
  spec.extent_m = 100;
  spec.lane_layers.traffic_lights = traffic_lights;
  return spec;
}

// The corridor's lights (lanes b0 and b1 stand in for junction lanes): b1 red, green from 3.5 s; b0 green, amber
// from 3.8 s. Both change inside the mover's observed 2 s at the 4 s round (2.1 .. 4.0 s).
std::vector<sim::FakeSignalChange> corridor_lights() {
  return {{1, "b0", 'G'}, {1, "b1", 'r'}, {35, "b1", 'G'}, {38, "b0", 'y'}};
}

ReplayRecord replay_with_lights(test::RasterCapture& capture, std::vector<sim::FakeSignalChange> lights) {
  const map::LaneGraph graph = test::three_lane_corridor();
  OnlinePredictor predictor(graph, capture, OnlinePredictorParams{});
  sim::FakeSimulator simulator(corridor_traffic(ScriptOptions{}), std::move(lights));
  sim::SimulatorConfig config;
  config.step_length_s = 0.1;
  simulator.start(config);
  return run_replay_loop(simulator, graph, loop_params(10), predictor);
}

// The prediction of `vehicle` at the round of `round_s`.
const OnlinePrediction& prediction_at(const ReplayRecord& r, const std::string& vehicle, double round_s,
                                      std::size_t* index = nullptr) {
  for (std::size_t i = 0; i < r.predictions.size(); ++i)
    if (r.predictions[i].vehicle_id == vehicle && std::abs(r.prediction_round_s[i] - round_s) < 1e-9) {
      if (index != nullptr) *index = i;
      return r.predictions[i];
    }
  throw InternalError(fmt::format("no prediction of {} at the {} s round", vehicle, round_s));
}

// The dataset build's sample of `vehicle` at t0 from the whole recording (what `dataset build` would store).
data::Sample dataset_sample(const ReplayRecord& r, const map::LaneGraph& graph, const std::string& vehicle,
                            double t0_s) {
  std::size_t track = 0;
  while (r.recording.tracks.at(track).id != vehicle) ++track;
  const pipeline::WindowSampler offline(graph, r.recording, "corridor", "corridor", pipeline::SampleParams{});
  return offline.assemble(offline.label(track, t0_s), std::nullopt);
}

TEST(ReplaySignals, TheNetworkSeesTheLiveLightsOfTheLastTwoSecondsAsADatasetSampleDrawsThem) {
  test::RasterCapture capture(traffic_light_spec(true));
  const ReplayRecord r = replay_with_lights(capture, corridor_lights());
  ASSERT_EQ(capture.rasters.size(), r.predictions.size());
  // The recorder's rows, as a dataset build stores them (changes only).
  const std::vector<data::SignalChange> rows = {{1, "b0", 'G'}, {1, "b1", 'r'}, {35, "b1", 'G'}, {38, "b0", 'y'}};
  EXPECT_EQ(r.signals.changes, rows);

  const map::LaneGraph graph = test::three_lane_corridor();
  std::size_t index = 0;
  const double t0 = prediction_at(r, "mover", 4.0, &index).made_at_s;
  const data::Sample sample = dataset_sample(r, graph, "mover", t0);
  // Observed step i is at t0 - (19 - i) * 0.1 s: b1 stop before 3.5 s, go after; b0 go, stop from 3.8 s.
  std::vector<predictor::LaneSignal> expected;
  for (std::size_t step = 0; step < 20; ++step) {
    const double t = t0 - static_cast<double>(19 - step) * 0.1;
    const map::LaneIndex b0 = *graph.find("b0");
    const map::LaneIndex b1 = *graph.find("b1");
    const auto state = [](bool stop) { return stop ? data::SignalState::stop : data::SignalState::go; };
    std::vector<predictor::LaneSignal> at_step = {{step, b0, state(t > 3.8 - 1e-6)}, {step, b1, state(t < 3.5 - 1e-6)}};
    std::sort(at_step.begin(), at_step.end(), [](const auto& a, const auto& b) { return a.lane < b.lane; });
    expected.insert(expected.end(), at_step.begin(), at_step.end());
  }
  std::vector<predictor::LaneSignal> dataset_signals;
  predictor::sample_signals(sample, predictor::resolve_signals(r.signals, graph), 0.1, dataset_signals);
  ASSERT_EQ(dataset_signals.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(dataset_signals[k].step, expected[k].step) << k;
    EXPECT_EQ(dataset_signals[k].lane, expected[k].lane) << k;
    EXPECT_EQ(dataset_signals[k].state, expected[k].state) << k;
  }

  const predictor::Rasterizer rasterizer(capture.raster_spec());
  std::vector<float> drawn(rasterizer.spec().floats_per_sample());
  rasterizer.render(sample, &graph, 0.0, drawn, expected);
  const std::vector<float>& seen = capture.rasters.at(index);
  EXPECT_EQ(seen, drawn);
  // The lights changed inside the window: frame 0 (t0 - 1.9 s) shows b1 stop and b0 go, frame 4 (t0) the reverse.
  const auto light_layer = [&](std::size_t frame) { return test::traffic_light_layer(rasterizer.spec(), seen, frame); };
  const std::vector<float> first_frame = light_layer(0);
  EXPECT_EQ(std::set<float>(first_frame.begin(), first_frame.end()), (std::set<float>{-1.0F, 0.0F, 1.0F}));
  std::vector<float> reversed(first_frame.size());
  std::transform(first_frame.begin(), first_frame.end(), reversed.begin(), [](float v) { return -v; });
  EXPECT_EQ(light_layer(4), reversed);
}

TEST(ReplaySignals, WithoutTheLayerNothingIsRecordedAndWithoutLightsTheLayerIsEmpty) {
  // A config without the layer: the lights are not read, the rasters are those drawn without any signal.
  test::RasterCapture plain(traffic_light_spec(false));
  const ReplayRecord without_layer = replay_with_lights(plain, corridor_lights());
  EXPECT_TRUE(without_layer.signals.changes.empty());
  const map::LaneGraph graph = test::three_lane_corridor();
  const predictor::Rasterizer rasterizer(plain.raster_spec());
  std::vector<float> drawn(rasterizer.spec().floats_per_sample());
  std::size_t index = 0;
  const double t0 = prediction_at(without_layer, "mover", 4.0, &index).made_at_s;
  rasterizer.render(dataset_sample(without_layer, graph, "mover", t0), &graph, 0.0, drawn);
  EXPECT_EQ(plain.rasters.at(index), drawn);

  // A net without lights: the layer is drawn, all zeros (as a dataset of such a net draws it).
  test::RasterCapture lights(traffic_light_spec(true));
  const ReplayRecord no_lights = replay_with_lights(lights, {});
  EXPECT_TRUE(no_lights.signals.changes.empty());
  ASSERT_FALSE(lights.rasters.empty());
  for (const std::vector<float>& raster : lights.rasters)
    for (std::size_t frame = 0; frame < predictor::raster_frame_count; ++frame) {
      const std::vector<float> layer = test::traffic_light_layer(lights.raster_spec(), raster, frame);
      ASSERT_TRUE(std::all_of(layer.begin(), layer.end(), [](float v) { return v == 0; }));
    }
}

TEST(ReplayOptionsCheck, BadOptionsAreConfigErrors) {
  ReplayOptions o;
  o.scenario = "s.json";
  o.model = "m";
  o.out = "out";
  EXPECT_NO_THROW(o.validate());
  o.every_s = 0;
  EXPECT_THROW(o.validate(), ConfigError);
  o.every_s = 0.5;
  o.radius_m = -1;
  EXPECT_THROW(o.validate(), ConfigError);
  EXPECT_THROW(EgoSelection::parse(""), ConfigError);
  o.radius_m = 50;
  o.ego_control = EgoRunOptions{};  // an ego policy needs an ego, and is the only controller
  EXPECT_NO_THROW(o.validate());
  o.ego = EgoSelection::parse("none");
  EXPECT_THROW(o.validate(), ConfigError);
  o.ego = EgoSelection::parse("auto");
  o.on_step = [](sim::Simulator&, const std::string&, double, std::span<const OnlinePrediction>) {};
  EXPECT_THROW(o.validate(), ConfigError);
  ReplayLoopParams p = loop_params(5);
  p.every_s = 0.25;  // not a whole number of 0.1 s steps
  EXPECT_THROW(p.validate(), ConfigError);
}

}  // namespace
}  // namespace actseq::replay
