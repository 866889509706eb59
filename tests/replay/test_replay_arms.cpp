// The replay's predictors besides the network (--predictor map-heuristic, knn, cruise) on the FakeSimulator's
// corridor: each predicts every round from the same online samples; the map heuristic sees the mover's lane change
// that always cruise never does; k-NN gives its training futures' mean; and the options are checked before any work.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/replay/replay.hpp"
#include "actseq/replay/replay_online.hpp"
#include "actseq/replay/replay_predictors.hpp"
#include "actseq/sim/fake_simulator.hpp"
#include "actseq/test/map_builders.hpp"
#include "actseq/test/prediction_samples.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::replay {
namespace {

namespace fs = std::filesystem;
using data::Action;

//   y=7.0   a2 ===============> b2 ===============>   "behind" at 11 m/s
//   y=3.5   a1 ===============> b1 ===============>   "ahead" at 9 m/s
//   y=0.0   a0 ===============> b0 ===============>   "mover" changes from a0 to a1 at 3-6 s
//           x=0               x=100              x=200
sim::VehicleState state_at(double x, double y, double lateral_mps, double speed_mps) {
  sim::VehicleState s;
  s.front_m = {x, y};
  s.angle_deg = 90;  // heading +x
  s.speed_mps = speed_mps;
  s.lateral_speed_mps = lateral_mps;
  const int lane = static_cast<int>(std::lround(std::clamp(y, 0.0, 7.0) / 3.5));
  s.lane_id = fmt::format("{}{}", x < 100 ? 'a' : 'b', lane);
  return s;
}

std::vector<sim::FakeVehicle> corridor_traffic(std::size_t steps) {
  std::vector<sim::FakeVehicle> cars;
  const auto add = [&](const std::string& id, double x0, double y0, double speed, bool changes_lane) {
    sim::FakeVehicle car;
    car.id = id;
    car.info.length_m = 4.5;
    car.first_step = 1;
    for (std::size_t step = 1; step <= steps; ++step) {
      const double t = 0.1 * static_cast<double>(step);
      const bool changing = changes_lane && t > 3.0 && t <= 6.0;
      const double y = !changes_lane || t <= 3.0 ? y0 : y0 + 3.5 * std::min(1.0, (t - 3.0) / 3.0);
      car.states.push_back(
          state_at(x0 + speed * 0.1 * static_cast<double>(step - 1), y, changing ? 3.5 / 3.0 : 0, speed));
    }
    cars.push_back(std::move(car));
  };
  add("ahead", 40, 3.5, 9, false);
  add("mover", 20, 0.0, 10, true);
  add("behind", 5, 7.0, 11, false);
  return cars;
}

ReplayRecord replay_with(const predictor::SamplePredictor& model, double duration_s = 7.0) {
  const map::LaneGraph graph = test::three_lane_corridor();
  OnlinePredictor predictor(graph, model, OnlinePredictorParams{});
  sim::FakeSimulator simulator(corridor_traffic(static_cast<std::size_t>(std::lround(duration_s * 10))));
  sim::SimulatorConfig config;
  config.step_length_s = 0.1;
  simulator.start(config);
  ReplayLoopParams params;
  params.ego = EgoSelection::parse("none");
  params.duration_s = duration_s;
  params.noise_seed = 5;
  params.city = "corridor";
  params.frame_every_s = 0;
  return run_replay_loop(simulator, graph, params, predictor);
}

// The largest p(action) over the horizon among `vehicle`'s predictions made in [from_s, to_s].
float peak(const ReplayRecord& r, const std::string& vehicle, Action action, double from_s, double to_s) {
  float best = 0;
  for (const OnlinePrediction& p : r.predictions)
    if (p.vehicle_id == vehicle && p.made_at_s >= from_s - 1e-6 && p.made_at_s <= to_s + 1e-6)
      best = std::max(best, p.max_probability(action));
  return best;
}

// The median over `vehicle`'s predictions of p(action) over the horizon.
float median_peak(const ReplayRecord& r, const std::string& vehicle, Action action) {
  std::vector<float> peaks;
  for (const OnlinePrediction& p : r.predictions)
    if (p.vehicle_id == vehicle) peaks.push_back(p.max_probability(action));
  if (peaks.empty()) return 1.0F;
  std::nth_element(peaks.begin(), peaks.begin() + static_cast<std::ptrdiff_t>(peaks.size() / 2), peaks.end());
  return peaks[peaks.size() / 2];
}

void expect_distributions(const ReplayRecord& r) {
  ASSERT_FALSE(r.predictions.empty());
  for (const OnlinePrediction& p : r.predictions)
    for (const auto& row : p.probabilities) {
      float sum = 0;
      for (const float v : row) sum += v;
      EXPECT_NEAR(sum, 1.0, 1e-5) << p.vehicle_id << " at " << p.made_at_s;
    }
}

TEST(ReplayArms, MapHeuristicSeesTheMoversLaneChangeThatAlwaysCruiseNeverPredicts) {
  const map::LaneGraph graph = test::three_lane_corridor();
  const LaneGraphHeuristic heuristic(graph, {}, kReplayFutureSteps, 0.1);
  const CruisePredictor cruise(kReplayFutureSteps);
  const ReplayRecord by_rule = replay_with(heuristic);
  const ReplayRecord by_cruise = replay_with(cruise);
  expect_distributions(by_rule);
  expect_distributions(by_cruise);
  // The same rounds and vehicles: only the probabilities differ.
  ASSERT_EQ(by_rule.predictions.size(), by_cruise.predictions.size());
  for (std::size_t i = 0; i < by_rule.predictions.size(); ++i) {
    EXPECT_EQ(by_rule.predictions[i].vehicle_id, by_cruise.predictions[i].vehicle_id);
    EXPECT_EQ(by_rule.predictions[i].made_at_s, by_cruise.predictions[i].made_at_s);
  }
  // Mid-change (4-5 s) the rule predicts the left change; cruise gives it nothing, ever.
  EXPECT_GT(peak(by_rule, "mover", Action::change_left, 4.0, 5.0), 0.5F);
  EXPECT_EQ(peak(by_cruise, "mover", Action::change_left, 0.0, 7.0), 0.0F);
  for (const OnlinePrediction& p : by_cruise.predictions) EXPECT_EQ(p.max_probability(Action::cruise), 1.0F);
  // The straight cars: the recording's noise makes the rule raise a lane change now and then, but mostly it keeps
  // them in lane.
  for (const char* straight : {"ahead", "behind"}) {
    EXPECT_LT(median_peak(by_rule, straight, Action::change_left), 0.2F) << straight;
    EXPECT_LT(median_peak(by_rule, straight, Action::change_right), 0.2F) << straight;
  }
}

TEST(ReplayArms, KnnPredictsTheMeanOfItsNearestTrainingFutures) {
  // Two training samples, one turning left at every step, one cruising: with k = 2 every step is half and half.
  const test::ScratchDir dir("replay_knn");
  test::write_prediction_dataset(
      dir.path(), {{"train",
                    {test::straight_target("t", 0, 1.0, 0.0, test::future_with(Action::turn_left, 0, 30)),
                     test::straight_target("t", 1, 0.5, 0.0, test::future_with(Action::cruise, 0, 0))}}});
  PredictorChoice choice;
  choice.kind = PredictorKind::knn;
  choice.knn_data = dir.path();
  choice.knn.k = 2;
  const std::unique_ptr<predictor::SamplePredictor> knn = fit_knn(choice, kReplayFutureSteps);
  EXPECT_EQ(knn->name(), "knn-2");
  const ReplayRecord r = replay_with(*knn, 4.0);
  expect_distributions(r);
  for (const OnlinePrediction& p : r.predictions)
    for (const auto& row : p.probabilities) {
      EXPECT_FLOAT_EQ(row[static_cast<std::size_t>(Action::turn_left)], 0.5F);
      EXPECT_FLOAT_EQ(row[static_cast<std::size_t>(Action::cruise)], 0.5F);
    }
  // k beyond the training set and a split that is not there are refused naming what is wrong.
  choice.knn.k = 3;
  EXPECT_THROW(fit_knn(choice, kReplayFutureSteps), ConfigError);
  choice.knn.k = 2;
  choice.knn_split = "val";
  try {
    fit_knn(choice, kReplayFutureSteps);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--knn-data"), std::string::npos) << e.what();
  }
}

TEST(ReplayArms, ThePredictorsOptionsAreCheckedBeforeAnyWork) {
  const test::ScratchDir dir("replay_arms_options");
  ReplayOptions o;
  o.scenario = "scenario.json";
  o.out = dir / "out";
  o.ego = EgoSelection::parse("none");
  const auto refused = [&](const std::string& expected) {
    try {
      o.validate();
      ADD_FAILURE() << "expected a ConfigError naming " << expected;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  refused("--model");  // the network needs its folder
  o.predictor.kind = PredictorKind::cruise;
  EXPECT_NO_THROW(o.validate());  // no model needed
  o.model = "model";
  refused("--model");  // and none is taken
  o.model.clear();
  o.predictor.kind = PredictorKind::knn;
  refused("--knn-data");
  o.predictor.knn_data = dir.path();
  EXPECT_NO_THROW(o.validate());
  o.predictor.kind = PredictorKind::map_heuristic;
  refused("--knn-data");  // only for knn
  o.predictor.knn_data.clear();
  o.hysteresis = {0.3, 0.6};
  refused("--hysteresis");
  EXPECT_EQ(parse_predictor_kind("map-heuristic"), PredictorKind::map_heuristic);
  EXPECT_FALSE(parse_predictor_kind("oracle"));
}

}  // namespace
}  // namespace actseq::replay
