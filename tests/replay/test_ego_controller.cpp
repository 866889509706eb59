// The gap-opening ego controller on scripted cut-ins: who it reacts to, how gently, and through the replay's hook
// on the FakeSimulator.
//
// The road of every fixture: one edge "E" heading east (+x), three lanes, the ego in the middle one.
//
//     lane 2   ......................[ L ahead ]......     L: neighbour ahead on the left
//     lane 1   ..[ ego ]-->.............................
//     lane 0   ......................[ R ahead ]......     R: neighbour ahead on the right
//
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/replay/ego_controller.hpp"
#include "actseq/replay/ego_run.hpp"
#include "actseq/replay/oracle_degradation.hpp"
#include "actseq/sim/fake_simulator.hpp"

namespace actseq::replay {
namespace {

constexpr double kEgoSpeed = 14.0;

EgoView ego_view() { return EgoView{"E", 1, {0.0, 0.0}, 0.0, kEgoSpeed}; }

// A neighbour whose front bumper is `ahead_m` in front of the ego's (5 m long, so its rear is 5 m less).
NeighbourOutlook neighbour(const std::string& id, int lane, double ahead_m, LaneChangeOutlook outlook,
                           double speed_mps = 11.0) {
  return {NeighbourView{id, "E", lane, {ahead_m, 1.0}, 5.0, speed_mps}, outlook};
}

LaneChangeOutlook right(double p) { return {0.0, p}; }
LaneChangeOutlook left(double p) { return {p, 0.0}; }

TEST(GapOpening, NeighbourAheadOnTheLeftLikelyToChangeRightSlowsTheEgoGently) {
  const std::vector<NeighbourOutlook> traffic{neighbour("L", 2, 30.0, right(0.8))};
  const GapOpeningParams params;
  const GapOpeningDecision d = decide_gap_opening(ego_view(), traffic, params);
  ASSERT_TRUE(d.target_speed_mps.has_value());
  EXPECT_EQ(d.cause_id, "L");
  EXPECT_DOUBLE_EQ(d.cut_in_probability, 0.8);
  // v* = (gap + h (v_n - v_e / 2)) / (T + h / 2) = (25 + 3 (11 - 7)) / (1.8 + 1.5) = 37 / 3.3
  EXPECT_NEAR(*d.target_speed_mps, 37.0 / 3.3, 1e-9);
  // Gentle: the ramp never asks for more than max_decel.
  EXPECT_NEAR((kEgoSpeed - *d.target_speed_mps) / d.duration_s, params.max_decel_mps2, 1e-9);
}

TEST(GapOpening, TheSlowdownIsCappedAtMaxDecelOverTheHorizon) {
  // Very close and slow: v* from the formula is ~0, but the ego only sheds max_decel * horizon = 4.5 m/s.
  const std::vector<NeighbourOutlook> traffic{neighbour("L", 2, 6.0, right(0.9), 2.0)};
  const GapOpeningDecision d = decide_gap_opening(ego_view(), traffic, {});
  ASSERT_TRUE(d.target_speed_mps.has_value());
  EXPECT_NEAR(*d.target_speed_mps, kEgoSpeed - 4.5, 1e-9);
  EXPECT_NEAR(d.duration_s, 3.0, 1e-9);
}

TEST(GapOpening, BelowTheThresholdNothingHappens) {
  const std::vector<NeighbourOutlook> traffic{neighbour("L", 2, 20.0, right(0.3))};
  EXPECT_FALSE(decide_gap_opening(ego_view(), traffic, {}).target_speed_mps.has_value());
  GapOpeningParams sensitive;
  sensitive.cut_in_threshold = 0.25;  // the same neighbour, a lower threshold
  EXPECT_TRUE(decide_gap_opening(ego_view(), traffic, sensitive).target_speed_mps.has_value());
}

TEST(GapOpening, OnlyChangesTowardTheEgosLaneCount) {
  // On the left changing left, on the right changing right: both move away from the ego.
  const std::vector<NeighbourOutlook> away{neighbour("L", 2, 20.0, left(0.9)), neighbour("R", 0, 20.0, right(0.9))};
  EXPECT_FALSE(decide_gap_opening(ego_view(), away, {}).target_speed_mps.has_value());
  // On the right changing left: toward the ego.
  const std::vector<NeighbourOutlook> toward{neighbour("R", 0, 20.0, left(0.9))};
  EXPECT_EQ(decide_gap_opening(ego_view(), toward, {}).cause_id, "R");
}

TEST(GapOpening, NeighboursBehindTwoLanesAwayOnAnotherRoadOrFarAheadAreIgnored) {
  EgoView ego = ego_view();
  ego.lane_index = 0;  // two lanes away from lane 2
  const std::vector<NeighbourOutlook> two_lanes{neighbour("L", 2, 20.0, right(0.9))};
  EXPECT_FALSE(decide_gap_opening(ego, two_lanes, {}).target_speed_mps.has_value());

  const std::vector<NeighbourOutlook> behind{neighbour("B", 2, -10.0, right(0.9))};
  EXPECT_FALSE(decide_gap_opening(ego_view(), behind, {}).target_speed_mps.has_value());

  NeighbourOutlook other_road = neighbour("O", 2, 20.0, right(0.9));
  other_road.neighbour.road_id = "F";
  EXPECT_FALSE(decide_gap_opening(ego_view(), std::vector{other_road}, {}).target_speed_mps.has_value());

  const std::vector<NeighbourOutlook> far{neighbour("F", 2, 80.0, right(0.9))};
  EXPECT_FALSE(decide_gap_opening(ego_view(), far, {}).target_speed_mps.has_value());

  EgoView in_junction = ego_view();
  in_junction.road_id = ":C_0";
  EXPECT_FALSE(decide_gap_opening(in_junction, two_lanes, {}).target_speed_mps.has_value());
}

TEST(GapOpening, LookingBehindSeesAFasterCarMergingBesideTheEgo) {
  // A car 3 m behind the ego's front on the left, 4 m/s faster, about to change right: ignored by default, watched
  // with max_behind_m = 10 (the gap it leaves once ahead is too short at first, so the ego eases off).
  const std::vector<NeighbourOutlook> beside{neighbour("M", 2, -3.0, right(0.9), kEgoSpeed + 4.0)};
  EXPECT_FALSE(decide_gap_opening(ego_view(), beside, {}).target_speed_mps.has_value());
  GapOpeningParams look_behind;
  look_behind.max_behind_m = 10.0;
  const GapOpeningDecision d = decide_gap_opening(ego_view(), beside, look_behind);
  ASSERT_TRUE(d.target_speed_mps.has_value());
  EXPECT_LT(*d.target_speed_mps, kEgoSpeed);
  EXPECT_EQ(d.cause_id, "M");
  const std::vector<NeighbourOutlook> far_behind{neighbour("M", 2, -12.0, right(0.9), kEgoSpeed + 4.0)};
  EXPECT_FALSE(decide_gap_opening(ego_view(), far_behind, look_behind).target_speed_mps.has_value());
}

TEST(GapOpening, GeometricAdjacencySeesACarOnTheRampBesideTheEgo) {
  // A car on the ramp edge "R", 3.2 m to the right and 20 m ahead, about to move left into the ego's lane.
  NeighbourOutlook ramp = neighbour("R", 0, 20.0, left(0.9));
  ramp.neighbour.road_id = "R";
  ramp.neighbour.front_m = {20.0, -3.2};
  ramp.neighbour.heading_rad = 0.2;
  EXPECT_FALSE(decide_gap_opening(ego_view(), std::vector{ramp}, {}).target_speed_mps.has_value());
  GapOpeningParams by_position;
  by_position.geometric_adjacency = true;
  EXPECT_EQ(decide_gap_opening(ego_view(), std::vector{ramp}, by_position).cause_id, "R");
  EgoView in_junction = ego_view();
  in_junction.road_id = ":M1_0";  // the ego inside the merge junction sees it too
  EXPECT_EQ(decide_gap_opening(in_junction, std::vector{ramp}, by_position).cause_id, "R");

  NeighbourOutlook crossing = ramp;  // driving across the ego's way
  crossing.neighbour.heading_rad = 1.5;
  EXPECT_FALSE(decide_gap_opening(ego_view(), std::vector{crossing}, by_position).target_speed_mps.has_value());
  NeighbourOutlook two_lanes = ramp;
  two_lanes.neighbour.front_m = {20.0, -6.4};
  EXPECT_FALSE(decide_gap_opening(ego_view(), std::vector{two_lanes}, by_position).target_speed_mps.has_value());
}

TEST(GapOpening, AFasterNeighbourFarEnoughAheadOpensTheGapByItself) {
  // 40 m ahead and 3 m/s faster: after 3 s the gap is 44 m > 1.8 s * 14 m/s.
  const std::vector<NeighbourOutlook> traffic{neighbour("L", 2, 40.0, right(0.9), 17.0)};
  EXPECT_FALSE(decide_gap_opening(ego_view(), traffic, {}).target_speed_mps.has_value());
}

TEST(GapOpening, TheClosestCallWins) {
  const std::vector<NeighbourOutlook> traffic{neighbour("far", 2, 30.0, right(0.9)),
                                              neighbour("near", 0, 12.0, left(0.6))};
  EXPECT_EQ(decide_gap_opening(ego_view(), traffic, {}).cause_id, "near");
}

GapOpeningParams yield_params() {
  GapOpeningParams params;
  params.decision = GapDecision::yield;
  return params;
}

TEST(CutInYield, ASlowCarFurtherAheadThanTheWantedGapMovesOnlyTheOpeningEgo) {
  // 31 m of gap (> 1.8 s * 14 m/s = 25.2 m), 6 m/s slower: `open` slows for it (and leaves room for the next driver),
  // `yield` waits until it is inside the wanted gap.
  const std::vector<NeighbourOutlook> traffic{neighbour("L", 2, 36.0, right(0.9), 8.0)};
  EXPECT_TRUE(decide_gap_opening(ego_view(), traffic, {}).target_speed_mps.has_value());
  CutInYield yield(yield_params());
  EXPECT_FALSE(yield.decide(ego_view(), traffic, 0.0).target_speed_mps.has_value());
  EXPECT_FALSE(yield.committed());
}

TEST(CutInYield, HoldsTheGapAfterTheOutlookFadesUntilTheCarIsIn) {
  CutInYield yield(yield_params());
  // 10 m of gap at the same speed, likely to cut in: both decisions slow down.
  const std::vector<NeighbourOutlook> coming{neighbour("L", 2, 15.0, right(0.8), kEgoSpeed)};
  const GapOpeningDecision first = yield.decide(ego_view(), coming, 0.0);
  ASSERT_TRUE(first.target_speed_mps.has_value());
  EXPECT_NEAR(*first.target_speed_mps, decide_gap_opening(ego_view(), coming, {}).target_speed_mps.value(), 1e-12);

  // A second later the prediction has faded (p 0.1) and the gap has grown to 20 m: `open` lets go (SUMO's driver
  // closes the gap again); `yield` still holds for L, at no more than its current speed.
  EgoView slower = ego_view();
  slower.speed_mps = 12.5;
  const std::vector<NeighbourOutlook> faded{neighbour("L", 2, 25.0, right(0.1), kEgoSpeed)};
  EXPECT_FALSE(decide_gap_opening(slower, faded, {}).target_speed_mps.has_value());
  const GapOpeningDecision held = yield.decide(slower, faded, 1.0);
  ASSERT_TRUE(held.target_speed_mps.has_value());
  EXPECT_EQ(held.cause_id, "L");
  EXPECT_LE(*held.target_speed_mps, slower.speed_mps);

  // Once L is in the ego's lane ahead, the ego is let go.
  const std::vector<NeighbourOutlook> in{neighbour("L", 1, 26.0, {}, kEgoSpeed)};
  EXPECT_FALSE(yield.decide(slower, in, 1.5).target_speed_mps.has_value());
  EXPECT_FALSE(yield.committed());
}

TEST(CutInYield, ACarThatNeverComesIsGivenUpAfterTheHorizonAndTwoSeconds) {
  CutInYield yield(yield_params());
  const std::vector<NeighbourOutlook> coming{neighbour("L", 2, 15.0, right(0.8), kEgoSpeed)};
  ASSERT_TRUE(yield.decide(ego_view(), coming, 10.0).target_speed_mps.has_value());
  const std::vector<NeighbourOutlook> staying{neighbour("L", 2, 15.0, {}, kEgoSpeed)};
  EXPECT_TRUE(yield.decide(ego_view(), staying, 14.9).target_speed_mps.has_value());
  EXPECT_FALSE(yield.decide(ego_view(), staying, 15.1).target_speed_mps.has_value());
  // Gone from the neighbours (left the radius): let go at once.
  ASSERT_TRUE(yield.decide(ego_view(), coming, 20.0).target_speed_mps.has_value());
  EXPECT_FALSE(yield.decide(ego_view(), {}, 20.1).target_speed_mps.has_value());
}

TEST(CutInYield, DecisionNamesRoundTrip) {
  EXPECT_EQ(parse_gap_decision("yield"), GapDecision::yield);
  EXPECT_EQ(parse_gap_decision(to_string(GapDecision::open)), GapDecision::open);
  EXPECT_FALSE(parse_gap_decision("brake").has_value());
}

TEST(GapOpening, ParametersOutsideTheirRangesAreConfigErrors) {
  GapOpeningParams p;
  p.cut_in_threshold = 0.0;
  EXPECT_THROW(p.validate(), ConfigError);
  p = {};
  p.max_decel_mps2 = 4.0;  // that is hard braking, not gap opening
  EXPECT_THROW(p.validate(), ConfigError);
  p = {};
  p.horizon_s = 5.0;  // beyond the predictions
  EXPECT_THROW(p.validate(), ConfigError);
  EXPECT_NO_THROW(GapOpeningParams{}.validate());
}

TEST(PredictionOutlook, MaxOverTheStepsStillAheadWithinTheHorizon) {
  std::array<std::array<float, data::action_count>, 30> steps{};
  for (auto& s : steps) s = {1.0F, 0.0F, 0.0F, 0.0F, 0.0F};
  steps[2] = {0.2F, 0.0F, 0.0F, 0.0F, 0.8F};   // lr at made_at + 0.3 s
  steps[20] = {0.4F, 0.0F, 0.0F, 0.6F, 0.0F};  // ll at made_at + 2.1 s
  const LaneChangeOutlook fresh = outlook_from_prediction(steps, 10.0, 10.0, 3.0);
  EXPECT_FLOAT_EQ(static_cast<float>(fresh.change_right), 0.8F);
  EXPECT_FLOAT_EQ(static_cast<float>(fresh.change_left), 0.6F);
  // Half a second later the lr step is in the past.
  const LaneChangeOutlook later = outlook_from_prediction(steps, 10.0, 10.5, 3.0);
  EXPECT_DOUBLE_EQ(later.change_right, 0.0);
  EXPECT_FLOAT_EQ(static_cast<float>(later.change_left), 0.6F);
  // A 1 s horizon does not reach the ll step.
  EXPECT_DOUBLE_EQ(outlook_from_prediction(steps, 10.0, 10.0, 1.0).change_left, 0.0);
}

TEST(LaneChangeTimeline, RecordedManeuversGiveTheOraclesOutlook) {
  LaneChangeRecorder recorder;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    recorder.observe(t, "a", (t >= 2.0 && t <= 4.0) ? -0.9 : 0.0);  // a changes right over [2, 4]
    recorder.observe(t, "b", t >= 9.0 ? 0.5 : 0.0);                 // b starts a left change at 9 s, still going
  }
  const LaneChangeTimeline timeline = std::move(recorder).finish();
  ASSERT_EQ(timeline.events().size(), 2U);
  EXPECT_DOUBLE_EQ(timeline.outlook("a", 0.0, 3.0).change_right, 1.0);  // starts within 3 s
  EXPECT_DOUBLE_EQ(timeline.outlook("a", 3.5, 3.0).change_right, 1.0);  // under way
  EXPECT_DOUBLE_EQ(timeline.outlook("a", 4.5, 3.0).change_right, 0.0);  // done
  EXPECT_DOUBLE_EQ(timeline.outlook("a", 0.0, 1.5).change_right, 0.0);  // beyond a 1.5 s horizon
  EXPECT_DOUBLE_EQ(timeline.outlook("b", 7.0, 3.0).change_left, 1.0);
  EXPECT_DOUBLE_EQ(timeline.outlook("nobody", 7.0, 3.0).change_left, 0.0);

  const LaneChangeTimeline read = parse_lane_changes_csv(format_lane_changes_csv(timeline), "lane_changes.csv");
  ASSERT_EQ(read.events().size(), 2U);
  EXPECT_EQ(read.events()[0].vehicle_id, "a");
  EXPECT_NEAR(read.events()[0].start_s, 2.0, 1e-9);
  EXPECT_EQ(read.events()[1].direction, Side::left);
}

TEST(LaneChangeTimeline, BrokenFilesNameTheLine) {
  try {
    parse_lane_changes_csv("VEHICLE_ID,START_S,END_S,DIRECTION\na,1,2,left\nb,3,x,right\n", "lc.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lc.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find('3'), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_lane_changes_csv("a,1,2,left\n", "lc.csv"), InputError);
  EXPECT_THROW(parse_lane_changes_csv("VEHICLE_ID,START_S,END_S,DIRECTION\na,1,2,up\n", "lc.csv"), InputError);
  EXPECT_THROW(parse_lane_changes_csv("VEHICLE_ID,START_S,END_S,DIRECTION\na,3,2,left\n", "lc.csv"), InputError);
}

// The FakeSimulator road: the ego at 14 m/s in lane 1 from x = 0, a car at 11 m/s in lane `lane` starting `ahead_m`
// in front; both heading east (SUMO angle 90).
sim::FakeSimulator scripted_road(int lane, double ahead_m) {
  const auto car = [](const std::string& id, int lane_index, double x0, double speed) {
    sim::FakeVehicle v;
    v.id = id;
    v.info.length_m = 5.0;
    v.road = {"E", lane_index};
    for (int k = 0; k < 60; ++k) {
      sim::VehicleState s;
      s.front_m = {x0 + speed * 0.1 * k, 3.2 * lane_index};
      s.angle_deg = 90.0;
      s.speed_mps = speed;
      s.lane_id = "E_" + std::to_string(lane_index);
      v.states.push_back(s);
    }
    return v;
  };
  sim::FakeSimulator fake({car("ego", 1, 0.0, kEgoSpeed), car("other", lane, ahead_m, 11.0)});
  sim::SimulatorConfig config;
  config.step_length_s = 0.1;
  fake.start(config);
  return fake;
}

// The prediction the replay would hand over: `other` changes right with probability p over the whole horizon.
OnlinePrediction predicted_change_right(double made_at_s, float p) {
  OnlinePrediction prediction;
  prediction.vehicle_id = "other";
  prediction.made_at_s = made_at_s;
  for (auto& step : prediction.probabilities) step = {1.0F - p, 0.0F, 0.0F, 0.0F, p};
  return prediction;
}

// Steps the fake `steps` times, calling the hook after each, and returns the ego's speed at each step (as the
// hook saw it: a speed change acts from the next step on).
std::vector<double> drive(sim::FakeSimulator& fake, EgoRun& run, float p, int steps) {
  std::vector<double> speeds;
  for (int k = 0; k < steps; ++k) {
    fake.step();
    speeds.push_back(fake.vehicle_state("ego").speed_mps);
    const std::vector<OnlinePrediction> predictions{predicted_change_right(fake.time_s(), p)};
    run.on_step(fake, "ego", fake.time_s(), predictions);
  }
  return speeds;
}

EgoRunOptions prediction_policy() {
  EgoRunOptions options;
  options.policy = EgoPolicy::prediction;
  return options;
}

TEST(EgoRunOnFakeSimulator, PredictedCutInFromTheLeftSlowsTheEgoGently) {
  sim::FakeSimulator fake = scripted_road(2, 25.0);
  EgoRun run(prediction_policy());
  const std::vector<double> speeds = drive(fake, run, 0.8F, 20);
  EXPECT_LT(speeds.back(), kEgoSpeed - 1.0);  // slowed down ...
  for (std::size_t k = 1; k < speeds.size(); ++k)
    // ... gently: 1.5 m/s^2, a little more where the fake rounds a ramp to whole steps; far from the -3 of hard braking
    EXPECT_GE(speeds[k] - speeds[k - 1], -1.6 * 0.1) << "step " << k;
  const EgoRunReport report = std::move(run).finish(fake.time_s());
  ASSERT_EQ(report.interventions.size(), 1U);
  EXPECT_EQ(report.interventions[0].cause_id, "other");
  // The scripted neighbour never moves over: a gap opened for nothing.
  EXPECT_FALSE(report.interventions[0].cause_cut_in);
  EXPECT_EQ(unnecessary_interventions(report.interventions), 1U);
  EXPECT_EQ(report.metrics.hard_braking_events, 0U);
  EXPECT_EQ(report.metrics.collisions, 0U);
  EXPECT_FALSE(report.arrived_s.has_value());
}

TEST(EgoRunOnFakeSimulator, AnEgoThatLeavesBeforeTheRunEndsArrived) {
  sim::FakeSimulator fake = scripted_road(2, 25.0);  // scripted for 60 steps
  EgoRun run(prediction_policy());
  drive(fake, run, 0.0F, 60);
  for (int k = 0; k < 10; ++k) fake.step();  // the replay goes on without its ego
  const EgoRunReport report = std::move(run).finish(fake.time_s());
  ASSERT_TRUE(report.arrived_s.has_value());
  EXPECT_NEAR(*report.arrived_s, 6.1, 1e-9);
  ASSERT_TRUE(report.metrics.travel_time_s.has_value());
  EXPECT_NEAR(*report.metrics.travel_time_s, 6.0, 1e-9);  // first seen at 0.1 s
}

TEST(EgoRunOnFakeSimulator, UnlikelyCutInLeavesTheEgoAlone) {
  sim::FakeSimulator fake = scripted_road(2, 25.0);
  EgoRun run(prediction_policy());
  for (const double v : drive(fake, run, 0.3F, 20)) EXPECT_DOUBLE_EQ(v, kEgoSpeed);
  EXPECT_TRUE(std::move(run).finish(fake.time_s()).interventions.empty());
}

TEST(EgoRunOnFakeSimulator, LikelyChangeBehindOrTwoLanesAwayLeavesTheEgoAlone) {
  sim::FakeSimulator behind = scripted_road(2, -15.0);
  EgoRun run_behind(prediction_policy());
  for (const double v : drive(behind, run_behind, 0.9F, 20)) EXPECT_DOUBLE_EQ(v, kEgoSpeed);

  sim::FakeSimulator two_lanes_away = scripted_road(3, 25.0);
  EgoRun run_far(prediction_policy());
  for (const double v : drive(two_lanes_away, run_far, 0.9F, 20)) EXPECT_DOUBLE_EQ(v, kEgoSpeed);
}

TEST(EgoRunOnFakeSimulator, TheDefaultPolicyNeverIntervenes) {
  sim::FakeSimulator fake = scripted_road(2, 25.0);
  EgoRun run(EgoRunOptions{});
  for (const double v : drive(fake, run, 0.95F, 20)) EXPECT_DOUBLE_EQ(v, kEgoSpeed);
}

TEST(EgoRunOnFakeSimulator, TheOracleReactsToTheReferenceLaneChangesOnly) {
  EgoRunOptions options;
  options.policy = EgoPolicy::oracle;
  options.reference = LaneChangeTimeline({{"other", 2.5, 5.0, Side::right}});  // within 3 s from t = 0
  sim::FakeSimulator fake = scripted_road(2, 25.0);
  EgoRun run(options);
  EXPECT_LT(drive(fake, run, 0.0F, 20).back(), kEgoSpeed - 1.0);  // predictions say nothing: the truth acts

  options.reference = LaneChangeTimeline({{"other", 2.5, 5.0, Side::left}});  // away from the ego
  sim::FakeSimulator fake2 = scripted_road(2, 25.0);
  EgoRun run2(options);
  for (const double v : drive(fake2, run2, 0.0F, 20)) EXPECT_DOUBLE_EQ(v, kEgoSpeed);
}

// Degraded oracles (issue #21): late, incomplete, noisy truth.
LaneChangeTimeline many_changes(std::size_t n) {
  std::vector<LaneChangeEvent> events;
  // The id is built by appending: GCC 12's -Wrestrict misfires on "v" + std::to_string(...) (its bug 105329).
  for (std::size_t k = 0; k < n; ++k) {
    std::string id = "v";
    id += std::to_string(k % 10);
    events.push_back({id, 10.0 * static_cast<double>(k), 10.0 * static_cast<double>(k) + 3, Side::right});
  }
  return LaneChangeTimeline(std::move(events));
}

TEST(OracleDegradation, ADelayedOracleLearnsOfTheChangeLater) {
  const LaneChangeTimeline truth({{"a", 10.0, 13.0, Side::right}});
  OracleDegradation late;
  late.delay_s = 1.0;
  const LaneChangeTimeline delayed = degrade_timeline(truth, late);
  EXPECT_EQ(truth.outlook("a", 7.5, 3.0).change_right, 1.0);    // 2.5 s ahead: the truth knows
  EXPECT_EQ(delayed.outlook("a", 7.5, 3.0).change_right, 0.0);  // 1 s late: not yet
  EXPECT_EQ(delayed.outlook("a", 8.5, 3.0).change_right, 1.0);
}

TEST(OracleDegradation, MissesDropThatShareOfTheChanges) {
  const LaneChangeTimeline truth = many_changes(200);
  EXPECT_EQ(degrade_timeline(truth, {}).events().size(), 200U);  // no degradation: the truth
  OracleDegradation all_missed;
  all_missed.miss_share = 1.0;
  EXPECT_TRUE(degrade_timeline(truth, all_missed).events().empty());
  OracleDegradation half;
  half.miss_share = 0.5;
  const std::size_t kept = degrade_timeline(truth, half).events().size();
  EXPECT_GT(kept, 70U);
  EXPECT_LT(kept, 130U);
  EXPECT_EQ(degrade_timeline(truth, half).events().size(), kept);  // deterministic for a seed
}

TEST(OracleDegradation, FalseAlarmsFallOnWhicheverVehicleTheEgoAsksAbout) {
  // 200 changes of 10 vehicles over 1993 s: 200 / (10 * 1993 / 3) = 0.030 changes per changer and 3 s slot.
  const LaneChangeTimeline truth = many_changes(200);
  OracleDegradation noisy;
  noisy.false_alarms_per_change = 2.0;
  const FalseAlarms alarms(truth, noisy);
  EXPECT_NEAR(alarms.slot_probability(), 2.0 * 200.0 / (10.0 * 1993.0 / 3.0), 1e-9);
  EXPECT_EQ(degrade_timeline(truth, noisy).events().size(), 200U);  // the timeline itself gets no made-up changes
  // A neighbour that is not in the timeline (it never changed lanes) gets false alarms too, at about q per slot.
  const auto alarmed_slots = [](const FalseAlarms& a, const std::string& id) {
    std::size_t n = 0;
    for (int slot = 0; slot < 2000; ++slot) {
      const LaneChangeOutlook o = a.outlook(id, 3.0 * slot + 1.0, 0.5);  // inside one slot
      n += (o.change_left > 0 || o.change_right > 0) ? 1 : 0;
    }
    return n;
  };
  const std::size_t hits = alarmed_slots(alarms, "beside_the_ego");
  EXPECT_GT(hits, 80U);  // 2000 * 0.060 = 120 expected
  EXPECT_LT(hits, 160U);
  EXPECT_EQ(alarmed_slots(alarms, "beside_the_ego"), hits);  // the same answer whenever it is asked
  OracleDegradation other_seed = noisy;
  other_seed.seed = 2;
  const LaneChangeOutlook first = alarms.outlook("beside_the_ego", 0.0, 3000.0);
  EXPECT_TRUE(first.change_left > 0 && first.change_right > 0);  // both sides over a long look
  EXPECT_EQ(FalseAlarms(truth, {}).outlook("beside_the_ego", 0.0, 3000.0).change_left, 0.0);  // none without the rate
  std::size_t differ = 0;
  for (int slot = 0; slot < 200; ++slot) {
    const auto any = [&](const FalseAlarms& a) {
      const LaneChangeOutlook o = a.outlook("beside_the_ego", 3.0 * slot + 1.0, 0.5);
      return o.change_left > 0 || o.change_right > 0;
    };
    differ += any(alarms) != any(FalseAlarms(truth, other_seed)) ? 1 : 0;
  }
  EXPECT_GT(differ, 0U);
}

TEST(OracleDegradation, OutOfRangeOrWithoutTheOracleIsAConfigError) {
  OracleDegradation bad;
  bad.delay_s = 4.0;  // beyond the 3 s the oracle looks ahead
  EXPECT_THROW(bad.validate(), ConfigError);
  bad = {};
  bad.miss_share = 1.5;
  EXPECT_THROW(bad.validate(), ConfigError);
  EgoRunOptions options;  // the default policy
  options.degradation.delay_s = 1.0;
  EXPECT_THROW(options.validate(), ConfigError);
  options.policy = EgoPolicy::oracle;
  EXPECT_NO_THROW(options.validate());
}

}  // namespace
}  // namespace actseq::replay
