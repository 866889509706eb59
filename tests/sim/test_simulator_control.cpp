// The replay ego's control calls on the FakeSimulator: a speed change ramps the reported speed deterministically and
// ends (or is released) back to the script.
#include <gtest/gtest.h>

#include <limits>
#include <optional>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/sim/fake_simulator.hpp"

namespace actseq::sim {
namespace {

// One car scripted at a constant 10 m/s for 40 steps of 0.1 s.
FakeSimulator constant_speed_car() {
  FakeVehicle car;
  car.id = "ego";
  for (int k = 0; k < 40; ++k) {
    VehicleState s;
    s.front_m = {static_cast<double>(k), 0};
    s.speed_mps = 10;
    s.lane_id = "E0_0";
    car.states.push_back(s);
  }
  FakeSimulator sim({car});
  SimulatorConfig config;
  config.step_length_s = 0.1;
  sim.start(config);
  return sim;
}

TEST(FakeSimulatorControl, ChangeSpeedRampsLinearlyOverTheDurationThenTheScriptTakesOver) {
  FakeSimulator sim = constant_speed_car();
  sim.step();
  sim.change_speed("ego", 4.0, 0.3);                           // 3 steps: 8, 6, 4 m/s
  EXPECT_DOUBLE_EQ(sim.vehicle_state("ego").speed_mps, 10.0);  // nothing happens before the next step
  std::vector<double> speeds;
  for (int k = 0; k < 4; ++k) {
    sim.step();
    speeds.push_back(sim.vehicle_state("ego").speed_mps);
  }
  EXPECT_EQ(speeds, (std::vector<double>{8.0, 6.0, 4.0, 10.0}));
}

TEST(FakeSimulatorControl, ReleaseGivesTheSpeedBackAtOnce) {
  FakeSimulator sim = constant_speed_car();
  sim.step();
  sim.change_speed("ego", 0.0, 1.0);
  sim.step();
  EXPECT_DOUBLE_EQ(sim.vehicle_state("ego").speed_mps, 9.0);
  sim.release_speed("ego");
  EXPECT_DOUBLE_EQ(sim.vehicle_state("ego").speed_mps, 10.0);
  sim.step();
  EXPECT_DOUBLE_EQ(sim.vehicle_state("ego").speed_mps, 10.0);
}

TEST(FakeSimulatorControl, BadArgumentsAndUnknownVehiclesAreErrors) {
  FakeSimulator sim = constant_speed_car();
  EXPECT_THROW(sim.change_speed("ego", 5, 1), MissingIdError);  // not on the road before the first step
  sim.step();
  EXPECT_THROW(sim.change_speed("ego", -1, 1), ConfigError);
  EXPECT_THROW(sim.change_speed("ego", 5, std::numeric_limits<double>::quiet_NaN()), ConfigError);
  EXPECT_THROW(sim.change_speed("nobody", 5, 1), MissingIdError);
  EXPECT_THROW(sim.release_speed("nobody"), MissingIdError);
}

// Three cars heading east (+x, SUMO angle 90): "ego" at x = 0 and "near" (front at 20 m) on lane E0_0, "side" (front
// at 10 m) on lane E0_1. The leader is the nearest car ahead on the same lane, gap bumper to bumper.
TEST(FakeSimulatorLeader, NearestCarAheadOnTheSameLane) {
  const auto car = [](const std::string& id, double x, const std::string& lane) {
    FakeVehicle v;
    v.id = id;
    v.info.length_m = 4.0;
    VehicleState s;
    s.front_m = {x, 0};
    s.angle_deg = 90;
    s.lane_id = lane;
    v.states = {s, s};
    return v;
  };
  FakeSimulator sim({car("ego", 0, "E0_0"), car("near", 20, "E0_0"), car("side", 10, "E0_1")});
  sim.start(SimulatorConfig{});
  sim.step();
  const std::optional<Leader> leader = sim.leader("ego", 100);
  ASSERT_TRUE(leader.has_value());
  EXPECT_EQ(leader->id, "near");
  EXPECT_DOUBLE_EQ(leader->gap_m, 16.0);
  EXPECT_FALSE(sim.leader("ego", 10).has_value());    // beyond the range asked for
  EXPECT_FALSE(sim.leader("near", 100).has_value());  // nobody ahead of the first car
  EXPECT_THROW((void)sim.leader("nobody", 100), MissingIdError);
}

}  // namespace
}  // namespace actseq::sim
