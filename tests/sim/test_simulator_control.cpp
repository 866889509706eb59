// The replay ego's control calls on the FakeSimulator: a speed change ramps the reported speed deterministically and
// ends (or is released) back to the script.
#include <gtest/gtest.h>

#include <limits>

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

}  // namespace
}  // namespace actseq::sim
