// Traffic-light states recorded from SUMO (label `sumo`): the fixture tests/fixtures/signals/one_signal.json has one
// signalised crossing C (netconvert's static program: 10 s green, 3 s amber per approach) and one priority merge P.
//
//         N             Q
//         |             |
//   W --> C ----------> P --> E
//         |
//         S
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "actseq/data/signals.hpp"
#include "actseq/sim/libsumo_simulator.hpp"
#include "actseq/sim/run.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/sim/scenario_build.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::sim {
namespace {

const std::filesystem::path kFixture = std::filesystem::path(TEST_DATA_DIR) / "signals" / "one_signal.json";

SimulationRun run_fixture(const std::filesystem::path& dir) {
  RunOptions options;
  options.work_dir = dir / "sumo";
  LibsumoSimulator sumo;
  return run_scenario(read_scenario(kFixture), options, sumo);
}

// The junction lane from `approach` to `exit`.
std::string junction_lane(const map::LaneGraph& graph, const std::string& approach, const std::string& exit) {
  for (const map::LaneIndex next : graph.lane(*graph.find(approach)).successors)
    for (const map::LaneIndex after : graph.lane(next).successors)
      if (graph.lane(after).external_id == exit) return graph.lane(next).external_id;
  ADD_FAILURE() << "no junction lane from " << approach << " to " << exit;
  return "";
}

TEST(SignalRecording, TheStoppedApproachReadsStopOnItsJunctionLaneAndGoWhenItMoves) {
  const test::ScratchDir dir("signals_one_signal");
  const SimulationRun run = run_fixture(dir.path());
  const data::SignalTimeline timeline(run.signals);
  const std::string west = junction_lane(run.graph, "W2C_0", "C2P_0");   // straight on, W to P
  const std::string north = junction_lane(run.graph, "N2C_0", "C2S_0");  // straight on, N to S
  // Only C's four links (two straight, W->S right, N->P left) carry states, each on its own junction lane; P's
  // junction lanes (a priority junction) carry none.
  ASSERT_EQ(timeline.lane_ids().size(), 4U);
  for (const std::string& id : timeline.lane_ids()) {
    EXPECT_TRUE(id.starts_with(":C_")) << id;
    EXPECT_TRUE(run.graph.lane(*run.graph.find(id)).has_traffic_control) << id;
  }
  std::size_t merge_lanes = 0;
  for (const map::Lane& lane : run.graph.lanes())
    if (lane.external_id.starts_with(":P_")) {
      ++merge_lanes;
      EXPECT_FALSE(lane.has_traffic_control) << lane.external_id;
    }
  EXPECT_GE(merge_lanes, 2U);  // C2P -> P2E and Q2P -> P2E cross P on junction lanes of their own

  // The program: each approach 10 s green, 3 s amber, then red while the other one has its 13 s. The first row is
  // the first step; every later row is a change, so the rows of a straight link go G -> y -> r -> G 100, 30 and
  // 130 steps apart.
  std::map<std::string, std::vector<data::SignalChange>> rows;
  for (const data::SignalChange& c : run.signals.changes) rows[c.lane_id].push_back(c);
  for (const std::string& lane : {west, north}) {
    const std::vector<data::SignalChange>& changes = rows[lane];
    ASSERT_GE(changes.size(), 6U) << lane;  // 60 s: more than two cycles of 26 s
    EXPECT_EQ(changes.front().step, 1U) << lane;
    for (std::size_t i = 1; i < changes.size(); ++i) {
      const char before = changes[i - 1].letter;
      const std::uint64_t held = changes[i].step - changes[i - 1].step;
      if (i > 1 || before != 'r') {  // the first row's phase began before the recording
        if (before == 'G') EXPECT_EQ(held, 100U) << lane << " row " << i;
        if (before == 'y') EXPECT_EQ(held, 30U) << lane << " row " << i;
        if (before == 'r') EXPECT_EQ(held, 130U) << lane << " row " << i;
      }
      EXPECT_EQ(std::string("Gyr").find(changes[i].letter), (std::string("Gyr").find(before) + 1) % 3) << lane;
    }
  }
  // The two straight links are never green at once.
  const auto position = [&](const std::string& lane) {
    return static_cast<std::size_t>(std::find(timeline.lane_ids().begin(), timeline.lane_ids().end(), lane) -
                                    timeline.lane_ids().begin());
  };
  const std::size_t w = position(west);
  const std::size_t n = position(north);
  for (std::uint64_t step = 1; step <= 600; ++step)
    EXPECT_FALSE(data::signal_state_of(*timeline.letter_at(w, step)) == data::SignalState::go &&
                 data::signal_state_of(*timeline.letter_at(n, step)) == data::SignalState::go)
        << step;

  // The cars of the west approach stand within 20 m of the stop line only while its junction lane says stop (red or
  // amber), or up to 1 s after it turned green (a standing car takes a moment to start); they cross on it too.
  const map::Lane& approach = run.graph.lane(*run.graph.find("W2C_0"));
  std::size_t waiting = 0;
  std::size_t crossing = 0;
  for (const VehicleTruth& vehicle : run.truth.vehicles)
    for (const TruthSample& s : vehicle.samples) {
      const std::uint64_t step = timeline.step_at(s.t_s);
      const std::optional<char> letter = timeline.letter_at(w, step);
      ASSERT_TRUE(letter);
      const std::string& lane = run.truth.lane_id(s);
      const double to_stop_line_m = (approach.centerline.back() - s.centre_m).norm();
      if (lane == "W2C_0" && s.speed_mps < 0.1 && to_stop_line_m < 20) {
        ++waiting;
        const std::optional<char> second_ago = timeline.letter_at(w, step - std::min<std::uint64_t>(step, 10));
        EXPECT_TRUE(data::signal_state_of(*letter) == data::SignalState::stop ||
                    (second_ago && data::signal_state_of(*second_ago) == data::SignalState::stop))
            << vehicle.id << " at " << s.t_s;
      }
      if (lane == west && s.speed_mps > 1) ++crossing;
    }
  EXPECT_GT(waiting, 20U);  // the approach queues at red: the test sees stopped cars
  EXPECT_GT(crossing, 20U);
}

// Querying the traffic lights changes nothing in the simulation: a run's truth (from which its recording, and so
// every dataset sample, is drawn) is byte-identical with and without recording the signals.
TEST(SignalRecording, RecordingSignalsLeavesTheTruthByteIdentical) {
  const test::ScratchDir dir("signals_identical");
  const Scenario scenario = read_scenario(kFixture);
  const auto truth_of = [&](bool with_signals, const std::string& name) {
    const PreparedScenario prepared = prepare_scenario(scenario, scenario.seed, 40, dir.path() / name);
    LibsumoSimulator sumo;
    sumo.start(prepared.config);
    data::SignalRecord signals;
    const GroundTruth truth = record_simulation(sumo, prepared.graph, 40, scenario.step_s, {}, nullptr, nullptr,
                                                with_signals ? &signals : nullptr);
    sumo.close();
    EXPECT_EQ(signals.changes.empty(), !with_signals);
    return format_truth_csv(truth) + format_vehicles_csv(truth);
  };
  const std::string with = truth_of(true, "with");
  EXPECT_GT(with.size(), 10000U);
  EXPECT_EQ(with, truth_of(false, "without"));
}

}  // namespace
}  // namespace actseq::sim
