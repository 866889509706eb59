// LibsumoSimulator against real SUMO: scripted vehicles forced through lane changes and turns get exactly the
// expected truth. Each TEST starts SUMO once and runs in its own process (ctest runs one test per process).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <tuple>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/sim/ground_truth.hpp"
#include "actseq/sim/libsumo_simulator.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/sim/scenario_build.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::sim {
namespace {

using data::Action;

using test::ScratchDir;

// The intersection4 scenario network (scenarios/networks/intersection4.*), rotated by 17 degrees:
//
//                    N
//                    |  C2N (2 lanes) ^   N2C (3 lanes) v
//      W --W2C-->    C    --C2E-->  E        approaches X2C: lane 0 right turn + straight, lane 1 straight,
//                    |                                       lane 2 left turn only
//                    S
struct Intersection {
  std::filesystem::path net_file;
  map::LaneGraph graph;
};

Intersection build_intersection(const std::filesystem::path& dir) {
  Scenario scenario = read_scenario(std::filesystem::path(ACTSEQ_SCENARIO_DIR) / "intersection4.json");
  RunDraws draws = draw_run_values(scenario, 1);
  draws.rotate_deg = 17.0;
  Intersection out;
  out.net_file = build_network(scenario, draws, dir);
  out.graph = map::read_sumo_net(out.net_file);
  return out;
}

SimulatorConfig config_for(const Intersection& x, const std::filesystem::path& dir, double lane_change_s) {
  SimulatorConfig config;
  config.net_file = x.net_file;
  config.end_s = 300;
  config.lane_change_duration_s = lane_change_s;
  config.error_log = dir / "sumo.log";
  return config;
}

struct Segment {
  Action action;
  std::size_t steps;
};
std::vector<Segment> segments(const VehicleTruth& v) {
  std::vector<Segment> out;
  for (const Action a : v.actions()) {
    if (out.empty() || out.back().action != a) out.push_back({a, 0});
    ++out.back().steps;
  }
  return out;
}

// Runs until both scripted vehicles arrived; asks each for its lane change 3 s after it appeared.
// `roads_after_change` gets where each vehicle is 5 s after the request (the change is done by then).
GroundTruth drive_scripted(LibsumoSimulator& sumo, const Intersection& x,
                           const std::vector<std::pair<std::string, int>>& lane_requests,
                           std::vector<VehicleRoad>& roads_after_change) {
  GroundTruthRecorder recorder(x.graph, 0.1);
  std::size_t arrived = 0;
  for (int step = 1; step <= 3000 && arrived < lane_requests.size(); ++step) {
    sumo.step();
    recorder.observe(sumo);
    arrived += sumo.arrived_ids().size();
    if (step == 30)
      for (const auto& [id, lane] : lane_requests) sumo.change_lane(id, lane, 1000.0);
    if (step == 80)
      for (const auto& request : lane_requests) roads_after_change.push_back(sumo.vehicle_road(request.first));
  }
  EXPECT_EQ(arrived, lane_requests.size()) << "scripted vehicles did not reach their destination";
  return std::move(recorder).finish();
}

TEST(LibsumoScripted, ForcedLaneChangesAndTurnsGiveExactlyTheExpectedTruth) {
  const ScratchDir dir("scripted");
  const Intersection x = build_intersection(dir);
  LibsumoSimulator sumo;
  sumo.start(config_for(x, dir, 3.0));
  // "left" enters W2C on the middle lane and must move left to lane 2 to turn left into C2N;
  // "right" enters S2C on the middle lane and must move right to lane 0 to turn right into C2E.
  sumo.add_vehicle({"left", {"W2C", "C2N"}, "DEFAULT_VEHTYPE", 0.0, 1, 10.0, 5.0});
  sumo.add_vehicle({"right", {"S2C", "C2E"}, "DEFAULT_VEHTYPE", 0.0, 1, 10.0, 5.0});
  sumo.set_lane_change_mode("left", 512);  // no lane changes of its own: only the one we request
  sumo.set_lane_change_mode("right", 512);
  std::vector<VehicleRoad> roads;
  const GroundTruth truth = drive_scripted(sumo, x, {{"left", 2}, {"right", 0}}, roads);
  sumo.close();
  ASSERT_EQ(roads.size(), 2u);
  EXPECT_EQ(roads[0].road_id, "W2C");
  EXPECT_EQ(roads[0].lane_index, 2);  // + lateral speed moved it to a higher index: left
  EXPECT_EQ(roads[1].road_id, "S2C");
  EXPECT_EQ(roads[1].lane_index, 0);

  ASSERT_EQ(truth.vehicles.size(), 2u);
  for (const auto& [id, change, turn] : {std::tuple{"left", Action::change_left, Action::turn_left},
                                         std::tuple{"right", Action::change_right, Action::turn_right}}) {
    SCOPED_TRACE(id);
    const VehicleTruth& v = truth.vehicles[*truth.find(id)];
    EXPECT_TRUE(v.labelable());
    const std::vector<Segment> seg = segments(v);
    ASSERT_EQ(seg.size(), 5u) << data::format_sequence(data::ordered_sequence(v.actions()));
    EXPECT_EQ(seg[0].action, Action::cruise);
    EXPECT_EQ(seg[1].action, change);
    EXPECT_EQ(seg[2].action, Action::cruise);
    EXPECT_EQ(seg[3].action, turn);
    EXPECT_EQ(seg[4].action, Action::cruise);
    EXPECT_NEAR(static_cast<double>(seg[0].steps), 30, 1);  // until the request
    EXPECT_NEAR(static_cast<double>(seg[1].steps), 30, 1);  // --lanechange.duration 3 s at 10 Hz
    // SUMO flips the front's lane id at the midpoint of the maneuver, not at its start; the truth's lane is the
    // centre's, half the 5 m length of travel later.
    std::size_t flip = 0;
    for (std::size_t k = 1; k < v.samples.size(); ++k)
      if (v.samples[k].lane != v.samples[k - 1].lane) {
        flip = k;
        break;
      }
    const double centre_delay_steps = 2.5 / v.samples[flip].speed_mps / 0.1;
    EXPECT_NEAR(static_cast<double>(flip), static_cast<double>(seg[0].steps) + 15.0 + centre_delay_steps, 1.5);
    // Cruising on the approach: the centre lies on the lane's centreline and heads along it (rotated network).
    const TruthSample& s = v.samples[10];
    const auto lane = x.graph.find(truth.lane_id(s));
    ASSERT_TRUE(lane.has_value()) << truth.lane_id(s);
    const geometry::Projection p = x.graph.project(*lane, s.centre_m);
    EXPECT_LT(std::abs(p.d_m), 0.05);
    EXPECT_LT(std::abs(geometry::wrap_angle(s.heading_rad - p.heading_rad)), 1e-3);
    EXPECT_GT(std::abs(std::remainder(s.heading_rad, std::numbers::pi / 2)), 0.1);  // not axis-aligned
  }
}

TEST(LibsumoScripted, CentreIsHalfALengthBehindSumosFrontBumper) {
  const ScratchDir dir("centre");
  const Intersection x = build_intersection(dir);
  LibsumoSimulator sumo;
  sumo.start(config_for(x, dir, 3.0));
  sumo.add_vehicle({"car", {"W2C", "C2E"}, "DEFAULT_VEHTYPE", 0.0, 1, 10.0, 20.0});
  sumo.step();
  const VehicleState state = sumo.vehicle_state("car");
  const VehicleInfo info = sumo.vehicle_info("car");
  EXPECT_DOUBLE_EQ(info.length_m, 5.0);  // SUMO's default passenger car
  GroundTruthRecorder recorder(x.graph, 0.1);
  recorder.observe(sumo);
  const GroundTruth truth = std::move(recorder).finish();
  const TruthSample& s = truth.vehicles.at(0).samples.at(0);
  // The front bumper projects 2.5 m further along the lane than the centre.
  const auto lane = *x.graph.find(state.lane_id);
  const double s_front = x.graph.project(lane, state.front_m).s_m;
  const double s_centre = x.graph.project(lane, s.centre_m).s_m;
  EXPECT_NEAR(s_front - s_centre, 2.5, 1e-3);
  EXPECT_NEAR(s_front, 20.0, 1e-3);  // inserted during this step at its departure position, front first
}

// The replay ego's control: slowDown reaches its target speed at the end of the duration; released, the car is
// SUMO's again and speeds up instead of following the rest of the ramp down.
TEST(LibsumoControl, ChangeSpeedReachesTheTargetAndReleaseGivesTheCarBackToSumo) {
  const ScratchDir dir("control");
  const Intersection x = build_intersection(dir);
  LibsumoSimulator sumo;
  sumo.start(config_for(x, dir, 3.0));
  sumo.add_vehicle({"ego", {"W2C", "C2E"}, "DEFAULT_VEHTYPE", 0.0, 1, 10.0, 5.0});
  sumo.step();
  ASSERT_NEAR(sumo.vehicle_state("ego").speed_mps, 10.0, 0.5);
  sumo.change_speed("ego", 3.0, 2.0);
  double slowest = 10.0;
  for (int k = 0; k < 25; ++k) {
    sumo.step();
    slowest = std::min(slowest, sumo.vehicle_state("ego").speed_mps);
  }
  EXPECT_NEAR(slowest, 3.0, 0.1);  // the target, reached at the end of the 2 s (SUMO's driver then goes on)

  const double before = sumo.vehicle_state("ego").speed_mps;
  sumo.change_speed("ego", 0.0, 10.0);  // a slow ramp to a stop ...
  for (int k = 0; k < 5; ++k) sumo.step();
  const double at_release = sumo.vehicle_state("ego").speed_mps;
  EXPECT_LT(at_release, before);
  sumo.release_speed("ego");  // ... abandoned: SUMO's driver accelerates again
  for (int k = 0; k < 20; ++k) sumo.step();
  EXPECT_GT(sumo.vehicle_state("ego").speed_mps, at_release + 1.0);

  EXPECT_THROW(sumo.change_speed("ego", -1.0, 1.0), ConfigError);
  EXPECT_THROW(sumo.change_speed("nobody", 1.0, 1.0), MissingIdError);
  EXPECT_THROW(sumo.release_speed("nobody"), MissingIdError);
  sumo.close();
}

TEST(LibsumoSimulator, IsAProcessWideSingleton) {
  LibsumoSimulator first;
  EXPECT_THROW(LibsumoSimulator second, ConfigError);
}

TEST(LibsumoSimulator, BadOptionBecomesOneLineExternalErrorWithSumosReason) {
  const ScratchDir dir("badoption");
  const Intersection x = build_intersection(dir);
  LibsumoSimulator sumo;
  SimulatorConfig config = config_for(x, dir, 3.0);
  config.extra_options = {"--no-such-sumo-option", "1"};
  try {
    sumo.start(config);
    FAIL() << "SUMO started with an unknown option";
  } catch (const ExternalError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("no-such-sumo-option"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_FALSE(sumo.running());
}

TEST(LibsumoSimulator, BrokenNetworkFileIsReportedWithSumosReason) {
  const ScratchDir dir("badnet");
  write_file_atomically(dir / "broken.net.xml", "<net><edge id=\"a\"><lane id=\"a_0\" shape=\"0,0\"");
  LibsumoSimulator sumo;
  SimulatorConfig config;
  config.net_file = dir / "broken.net.xml";
  config.error_log = dir / "sumo.log";
  try {
    sumo.start(config);
    FAIL() << "SUMO accepted a truncated network";
  } catch (const ExternalError& e) {
    EXPECT_NE(std::string(e.what()).find("SUMO failed to start"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("broken.net.xml"), std::string::npos) << e.what();
  }
}

TEST(LibsumoSimulator, MissingNetworkIsCaughtBeforeSumo) {
  LibsumoSimulator sumo;
  SimulatorConfig config;
  config.net_file = "/nonexistent/x.net.xml";
  EXPECT_THROW(sumo.start(config), InputError);
  EXPECT_FALSE(sumo.running());
}

}  // namespace
}  // namespace actseq::sim
