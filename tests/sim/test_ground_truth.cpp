// Ground-truth recorder against the scripted FakeSimulator: actions, labelability, pose conventions, truth.csv.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "actseq/sim/fake_simulator.hpp"
#include "actseq/sim/ground_truth.hpp"
#include "actseq/sim/run.hpp"
#include "actseq/test/map_builders.hpp"

namespace actseq::sim {
namespace {

using data::Action;
constexpr double pi = std::numbers::pi;

TEST(SumoConventions, AngleZeroIsNorthAndClockwise) {
  EXPECT_NEAR(heading_from_sumo_angle(0), pi / 2, 1e-12);          // north = +y
  EXPECT_NEAR(heading_from_sumo_angle(90), 0.0, 1e-12);            // east = +x
  EXPECT_NEAR(heading_from_sumo_angle(180), -pi / 2, 1e-12);       // south
  EXPECT_NEAR(std::abs(heading_from_sumo_angle(270)), pi, 1e-12);  // west
  EXPECT_NEAR(heading_from_sumo_angle(45), pi / 4, 1e-12);         // north-east
  EXPECT_NEAR(heading_from_sumo_angle(-90), heading_from_sumo_angle(270), 1e-12);
}

TEST(SumoConventions, CentreIsHalfALengthBehindTheFrontBumper) {
  // A 4 m car heading east with its front bumper at (10, 0) has its centre at (8, 0).
  const geometry::Point east = vehicle_centre({10, 0}, heading_from_sumo_angle(90), 4.0);
  EXPECT_NEAR(east.x(), 8.0, 1e-12);
  EXPECT_NEAR(east.y(), 0.0, 1e-12);
  // Heading north-east, 2*sqrt(2) m long, front at the origin: centre at (-1, -1).
  const geometry::Point ne = vehicle_centre({0, 0}, heading_from_sumo_angle(45), 2 * std::sqrt(2.0));
  EXPECT_NEAR(ne.x(), -1.0, 1e-12);
  EXPECT_NEAR(ne.y(), -1.0, 1e-12);
}

TEST(TrueAction, LaneChangeWinsOverTurnAndSignGivesTheSide) {
  EXPECT_EQ(true_action(0.0, map::TurnDirection::none), Action::cruise);
  EXPECT_EQ(true_action(0.8, map::TurnDirection::none), Action::change_left);
  EXPECT_EQ(true_action(-0.8, map::TurnDirection::none), Action::change_right);
  EXPECT_EQ(true_action(0.0, map::TurnDirection::left), Action::turn_left);
  EXPECT_EQ(true_action(0.0, map::TurnDirection::right), Action::turn_right);
  EXPECT_EQ(true_action(-0.5, map::TurnDirection::left), Action::change_right);
  EXPECT_EQ(true_action(0.0, map::TurnDirection::uturn), std::nullopt);
}

// Scripted states: `count` steps on `lane` at lateral speed `lateral_mps`, moving east from x.
void drive(FakeVehicle& v, const std::string& lane, int count, double lateral_mps = 0.0) {
  for (int i = 0; i < count; ++i) {
    VehicleState s;
    const double x = static_cast<double>(v.states.size());
    s.front_m = {x, 0.0};
    s.angle_deg = 90;  // east
    s.speed_mps = 10;
    s.lateral_speed_mps = lateral_mps;
    s.lane_id = lane;
    v.states.push_back(s);
  }
}

FakeVehicle vehicle(const std::string& id) {
  FakeVehicle v;
  v.id = id;
  v.info = {"car", "passenger", 4.0};
  return v;
}

GroundTruth record(const map::LaneGraph& graph, std::vector<FakeVehicle> vehicles, std::size_t steps) {
  FakeSimulator fake(std::move(vehicles));
  SimulatorConfig config;
  fake.start(config);
  GroundTruthRecorder recorder(graph, config.step_length_s);
  for (std::size_t k = 0; k < steps; ++k) {
    fake.step();
    recorder.observe(fake);
  }
  return std::move(recorder).finish();
}

// The four-way intersection of the test builders (lane ids W_in, W>N = left turn from the west, N_out, ...):
//
//                 N_in | N_out
//                  |   ^
//                  v   |
//   W_out <----  +-------+  <---- E_in
//   W_in  ---->  +-------+  ----> E_out
//                  |   ^
//                  v   |
//                S_out | S_in
TEST(GroundTruthRecorder, LaneChangeThenLeftTurnGivesTheScriptedSequenceWithTheTurnTimedAtTheCentre) {
  const map::LaneGraph graph = test::four_way_intersection();
  FakeVehicle car = vehicle("car");
  drive(car, "W_in", 10);
  drive(car, "W_in", 5, +0.9);  // moving left
  drive(car, "W_in", 3);
  drive(car, "W>N", 8);
  drive(car, "N_out", 5);

  const GroundTruth truth = record(graph, {car}, 40);
  ASSERT_EQ(truth.vehicles.size(), 1u);
  const VehicleTruth& v = truth.vehicles[0];
  EXPECT_TRUE(v.labelable());
  ASSERT_EQ(v.samples.size(), 31u);  // appears after step 1, 31 scripted states
  // The front drives 1 m a step: the centre, 2 m behind, reaches the turn two steps after it. The lane change is
  // not delayed (SUMO moves the whole body sideways while the lateral speed is not 0).
  std::vector<Action> expected(10, Action::cruise);
  expected.insert(expected.end(), 5, Action::change_left);
  expected.insert(expected.end(), 5, Action::cruise);
  expected.insert(expected.end(), 8, Action::turn_left);
  expected.insert(expected.end(), 3, Action::cruise);
  EXPECT_EQ(v.actions(), expected);
  EXPECT_EQ(data::format_sequence(data::ordered_sequence(v.actions())), "c,ll,c,tl,c");
  // Centre half a length (2 m) behind the front, timestamps on the step grid.
  EXPECT_NEAR(v.samples[0].centre_m.x(), -2.0, 1e-12);
  EXPECT_NEAR(v.samples[0].heading_rad, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(v.samples[0].t_s, 0.1);
  EXPECT_DOUBLE_EQ(v.samples[30].t_s, 3.1);
  EXPECT_EQ(truth.action_step_counts()[static_cast<std::size_t>(Action::turn_left)], 8u);
  EXPECT_EQ(truth.lane_id(v.samples[0]), "W_in");
  EXPECT_EQ(truth.lane_id(v.samples[19]), "W_in");  // the front is on W>N since sample 18
  EXPECT_EQ(truth.lane_id(v.samples[20]), "W>N");
  EXPECT_EQ(truth.lane_ids.size(), 3u);
}

// Lanes and turns are timed at the centre, whatever the length: a 10 m truck whose front enters the right turn W>S
// at sample 8 turns right once it has travelled 5 m more (sample 13), and its lane is W>S from then on.
TEST(GroundTruthRecorder, LaneAndTurnAreTheFrontsHalfALengthOfTravelEarlier) {
  const map::LaneGraph graph = test::four_way_intersection();
  FakeVehicle truck = vehicle("truck");
  truck.info = {"truck", "truck", 10.0};
  drive(truck, "W_in", 8);
  drive(truck, "W>S", 10);
  drive(truck, "S_out", 10);
  FakeVehicle car = vehicle("car");  // same script, half as long: 2 m behind
  car.info.length_m = 4.0;
  car.states = truck.states;

  const GroundTruth truth = record(graph, {truck, car}, 40);
  const VehicleTruth& t = truth.vehicles[*truth.find("truck")];
  const VehicleTruth& c = truth.vehicles[*truth.find("car")];
  ASSERT_EQ(t.samples.size(), 28u);
  std::vector<Action> expected(13, Action::cruise);
  expected.insert(expected.end(), 10, Action::turn_right);
  expected.insert(expected.end(), 5, Action::cruise);
  EXPECT_EQ(t.actions(), expected);
  EXPECT_EQ(truth.lane_id(t.samples[12]), "W_in");
  EXPECT_EQ(truth.lane_id(t.samples[13]), "W>S");
  EXPECT_EQ(truth.lane_id(t.samples[23]), "S_out");
  // The first 5 m (samples 0-4, odometer < 5 m) take the front's first state.
  EXPECT_EQ(truth.lane_id(t.samples[0]), "W_in");
  EXPECT_EQ(c.actions()[9], Action::cruise);
  EXPECT_EQ(c.actions()[10], Action::turn_right);
}

// A lane change keeps the steps of the lateral move, whatever the length; the lane id, which SUMO flips mid-move at
// the front, flips half a length later (test::three_lane_corridor, a 10 m truck from a1 over to a0).
TEST(GroundTruthRecorder, LaneChangeIsTheLateralSpeedOfTheStepItself) {
  const map::LaneGraph graph = test::three_lane_corridor();
  FakeVehicle truck = vehicle("truck");
  truck.info = {"truck", "truck", 10.0};
  drive(truck, "a1", 8);
  drive(truck, "a1", 4, -0.8);
  drive(truck, "a0", 4, -0.8);
  drive(truck, "a0", 10);
  const GroundTruth truth = record(graph, {truck}, 30);
  const VehicleTruth& t = truth.vehicles[0];
  ASSERT_EQ(t.samples.size(), 26u);
  std::vector<Action> expected(8, Action::cruise);
  expected.insert(expected.end(), 8, Action::change_right);
  expected.insert(expected.end(), 10, Action::cruise);
  EXPECT_EQ(t.actions(), expected);
  EXPECT_EQ(truth.lane_id(t.samples[16]), "a1");
  EXPECT_EQ(truth.lane_id(t.samples[17]), "a0");  // the front's sample 12, its first on a0
}

// A vehicle that stands still keeps the truth of the step the centre reached: a queue does not fill the trail.
TEST(GroundTruthRecorder, StandingStillHoldsTheCentresTruth) {
  const map::LaneGraph graph = test::four_way_intersection();
  FakeVehicle car = vehicle("car");
  drive(car, "W_in", 3);
  drive(car, "W>S", 1);                                                  // the front enters the turn at sample 3 ...
  for (int i = 0; i < 50; ++i) car.states.push_back(car.states.back());  // ... and stops there
  for (int i = 1; i <= 4; ++i) {  // moves on 1 m a step: the centre reaches the turn's start 2 m later
    car.states.push_back(car.states.back());
    car.states.back().front_m.x() += 1.0;
  }
  const GroundTruth truth = record(graph, {car}, 70);
  const std::vector<Action> actions = truth.vehicles[0].actions();
  ASSERT_EQ(actions.size(), 58u);
  for (std::size_t k = 0; k < 55; ++k) EXPECT_EQ(actions[k], Action::cruise) << k;
  EXPECT_EQ(actions[55], Action::turn_right);  // odometer 5 m: the front was at 3 m (sample 3) on the turn
  EXPECT_EQ(actions[56], Action::turn_right);
}

TEST(GroundTruthRecorder, RightChangeAndRightTurn) {
  const map::LaneGraph graph = test::four_way_intersection();
  FakeVehicle car = vehicle("car");
  drive(car, "W_in", 4);
  drive(car, "W_in", 6, -0.7);
  drive(car, "W_in", 2);
  drive(car, "W>S", 5);
  drive(car, "S_out", 3);
  const GroundTruth truth = record(graph, {car}, 30);
  EXPECT_EQ(data::format_sequence(data::ordered_sequence(truth.vehicles[0].actions())), "c,lr,c,tr,c");
}

TEST(GroundTruthRecorder, UTurnMakesTheVehicleNotLabelableAndTruthCsvLeavesItsActionsEmpty) {
  const map::LaneGraph graph = test::four_way_intersection(/*with_uturns=*/true);
  FakeVehicle turner = vehicle("turner");
  drive(turner, "W_in", 5);
  drive(turner, "W>W", 4);
  drive(turner, "W_out", 3);
  FakeVehicle other = vehicle("other");
  drive(other, "E_in", 6);

  const GroundTruth truth = record(graph, {turner, other}, 20);
  ASSERT_EQ(truth.vehicles.size(), 2u);
  EXPECT_EQ(truth.vehicles[0].not_labelable, NotLabelableReason::uturn);
  // The u-turn lane is the front's from sample 5: the centre's from sample 7 (2 m later).
  EXPECT_TRUE(truth.vehicles[0].samples[6].action.has_value());
  EXPECT_FALSE(truth.vehicles[0].samples[7].action.has_value());
  EXPECT_TRUE(truth.vehicles[1].labelable());
  EXPECT_EQ(truth.not_labelable_counts()[static_cast<std::size_t>(NotLabelableReason::uturn)], 1u);

  const std::string csv = format_truth_csv(truth);
  EXPECT_NE(csv.find("turner,0.1,-2.000,0.000,W_in,\n"), std::string::npos) << csv.substr(0, 200);
  EXPECT_NE(csv.find("other,0.1,-2.000,0.000,E_in,c\n"), std::string::npos);
  const std::string vehicles = format_vehicles_csv(truth);
  EXPECT_NE(vehicles.find("turner,car,passenger,4.00,12,0,uturn,\"\"\n"), std::string::npos) << vehicles;
  EXPECT_NE(vehicles.find("other,car,passenger,4.00,6,1,,\"c\"\n"), std::string::npos) << vehicles;
}

TEST(GroundTruthRecorder, TeleportLeavesAGapAndMakesTheVehicleNotLabelable) {
  const map::LaneGraph graph = test::four_way_intersection();
  FakeVehicle car = vehicle("car");
  drive(car, "W_in", 12);
  car.teleport_steps = {4};
  car.missing_steps = {4, 5, 6};
  const GroundTruth truth = record(graph, {car}, 15);
  const VehicleTruth& v = truth.vehicles[0];
  EXPECT_EQ(v.not_labelable, NotLabelableReason::teleport);
  EXPECT_EQ(v.samples.size(), 9u);
  EXPECT_NEAR(v.samples[4].t_s - v.samples[3].t_s, 0.4, 1e-9);  // the gap where it was off the road
}

// Back from a teleport, the lane is the front's again (the path before the jump is not the centre's): 4 m further on
// a 4 m car's centre would otherwise be 2 m "behind" on the lane it left.
TEST(GroundTruthRecorder, TeleportRestartsTheCentresTrail) {
  const map::LaneGraph graph = test::four_way_intersection();
  FakeVehicle car = vehicle("car");
  drive(car, "W_in", 4);
  drive(car, "S_out", 8);
  car.teleport_steps = {4};
  car.missing_steps = {4, 5, 6};
  const GroundTruth truth = record(graph, {car}, 15);
  const VehicleTruth& v = truth.vehicles[0];
  ASSERT_EQ(v.samples.size(), 9u);
  EXPECT_EQ(truth.lane_id(v.samples[3]), "W_in");
  EXPECT_EQ(truth.lane_id(v.samples[4]), "S_out");  // state 7, the first after the jump
}

TEST(GroundTruthRecorder, LaneMissingFromTheMapIsReportedNotGuessed) {
  const map::LaneGraph graph = test::four_way_intersection();
  FakeVehicle car = vehicle("car");
  drive(car, "W_in", 3);
  drive(car, "nowhere_0", 3);
  const GroundTruth truth = record(graph, {car}, 8);
  EXPECT_EQ(truth.vehicles[0].not_labelable, NotLabelableReason::unknown_lane);
  EXPECT_FALSE(truth.vehicles[0].samples[5].action.has_value());  // the centre reaches the front's sample 3
}

TEST(GroundTruthRecorder, SceneOfTheTruthKeepsVehicleOrderAndCentres) {
  const map::LaneGraph graph = test::four_way_intersection();
  FakeVehicle late = vehicle("late");
  late.first_step = 3;
  drive(late, "E_in", 4);
  FakeVehicle early = vehicle("early");
  drive(early, "W_in", 4);
  const GroundTruth truth = record(graph, {late, early}, 10);
  const data::Scene scene = truth.as_scene("town");
  ASSERT_EQ(scene.tracks.size(), 2u);
  EXPECT_EQ(scene.tracks[0].id, "early");  // first appearance order, not script order
  EXPECT_EQ(scene.tracks[1].id, "late");
  EXPECT_EQ(scene.city, "town");
  EXPECT_DOUBLE_EQ(scene.tracks[1].samples[0].t_s, 0.3);
  EXPECT_NEAR(scene.tracks[1].samples[0].x_m, -2.0, 1e-12);
}

}  // namespace
}  // namespace actseq::sim
