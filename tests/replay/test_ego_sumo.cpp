// The gap-opening ego in real SUMO on a scripted cut-in: the prediction-aware and the oracle ego keep a larger time gap
// to the car that cuts in, and brake less hard, than SUMO's default driver.
//
//   W2C (3 lanes, heading to the junction C 250 m ahead), rotated by 17 degrees:
//     lane 2   .........[ cutter 9 m/s ]....   forced to change right at t = 2.5 s (avoiding collisions only)
//     lane 1   [ ego 13 m/s ]-->.............  the ego stays in its lane (no lane changes of its own)
//     lane 0   ................................
#include <gtest/gtest.h>

#include <filesystem>

#include "actseq/map/readers.hpp"
#include "actseq/replay/ego_run.hpp"
#include "actseq/sim/libsumo_simulator.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/sim/scenario_build.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::replay {
namespace {

constexpr int kAvoidCollisionsOnly = 256;  // SUMO laneChangeMode: follow TraCI requests, only avoid collisions
constexpr int kOnlyRequested = 512;        // no lane changes of its own

std::filesystem::path build_intersection(const std::filesystem::path& dir) {
  const sim::Scenario scenario = sim::read_scenario(std::filesystem::path(ACTSEQ_SCENARIO_DIR) / "intersection4.json");
  sim::RunDraws draws = sim::draw_run_values(scenario, 1);
  draws.rotate_deg = 17.0;
  return sim::build_network(scenario, draws, dir);
}

// One 12 s pass of the cut-in with the ego under `options`; the predictions say "the cutter changes right" with
// p = 0.8 all along (a predictor that sees it coming).
EgoRunReport drive_cut_in(const std::filesystem::path& net_file, const std::filesystem::path& dir,
                          const EgoRunOptions& options) {
  sim::LibsumoSimulator sumo;  // one per process at a time: each pass starts and closes its own
  sim::SimulatorConfig config;
  config.net_file = net_file;
  config.end_s = 60;
  config.lane_change_duration_s = 3.0;
  config.error_log = dir / "sumo.log";
  sumo.start(config);
  sumo.add_vehicle({"ego", {"W2C", "C2E"}, "DEFAULT_VEHTYPE", 0.0, 1, 13.0, 5.0});
  sumo.add_vehicle({"cutter", {"W2C", "C2E"}, "DEFAULT_VEHTYPE", 0.0, 2, 9.0, 40.0});
  sumo.step();
  sumo.set_lane_change_mode("ego", kOnlyRequested);
  sumo.set_lane_change_mode("cutter", kAvoidCollisionsOnly);
  sumo.change_speed("cutter", 9.0, 1000.0);  // holds 9 m/s

  EgoRun run(options);
  for (int step = 1; step <= 120; ++step) {
    if (step == 25) sumo.change_lane("cutter", 1, 1000.0);
    OnlinePrediction prediction;
    prediction.vehicle_id = "cutter";
    prediction.made_at_s = sumo.time_s();
    for (auto& p : prediction.probabilities) p = {0.2F, 0.0F, 0.0F, 0.0F, 0.8F};
    run.on_step(sumo, "ego", sumo.time_s(), std::span(&prediction, 1));
    sumo.step();
  }
  const double end_s = sumo.time_s();
  sumo.close();
  return std::move(run).finish(end_s);
}

TEST(EgoInSumo, OpeningTheGapEarlyKeepsALargerTimeGapThanTheDefaultDriver) {
  const test::ScratchDir dir("ego_cut_in");
  const std::filesystem::path net = build_intersection(dir);

  const EgoRunReport by_default = drive_cut_in(net, dir, EgoRunOptions{});
  // The cutter did cut in, in front of the default ego.
  ASSERT_EQ(by_default.cut_ins.size(), 1U);
  EXPECT_EQ(by_default.cut_ins[0].vehicle_id, "cutter");
  ASSERT_TRUE(by_default.metrics.min_time_gap_after_cut_in_s.has_value());
  EXPECT_GE(by_default.metrics.hard_braking_events, 1U);  // SUMO's driver brakes hard when the cutter moves over

  EgoRunOptions prediction;
  prediction.policy = EgoPolicy::prediction;
  const EgoRunReport predicted = drive_cut_in(net, dir, prediction);

  EgoRunOptions oracle;
  oracle.policy = EgoPolicy::oracle;
  oracle.reference = by_default.lane_changes;  // the two-pass oracle: what the cutter did with the default ego
  const EgoRunReport truth = drive_cut_in(net, dir, oracle);

  for (const EgoRunReport* r : {&predicted, &truth}) {
    SCOPED_TRACE(std::string(to_string(r->policy)));
    ASSERT_EQ(r->cut_ins.size(), 1U);
    ASSERT_TRUE(r->metrics.min_time_gap_after_cut_in_s.has_value());
    EXPECT_GT(*r->metrics.min_time_gap_after_cut_in_s, *by_default.metrics.min_time_gap_after_cut_in_s + 0.1);
    EXPECT_EQ(r->metrics.hard_braking_events, 0U);
    EXPECT_LT(r->metrics.strongest_deceleration_mps2, by_default.metrics.strongest_deceleration_mps2);
    ASSERT_FALSE(r->interventions.empty());
    EXPECT_EQ(r->interventions[0].cause_id, "cutter");
    EXPECT_TRUE(r->interventions[0].cause_changed_lanes);
  }
  EXPECT_TRUE(by_default.interventions.empty());
  EXPECT_FALSE(by_default.arrived_s.has_value());  // still on its way to the junction after 12 s
}

}  // namespace
}  // namespace actseq::replay
