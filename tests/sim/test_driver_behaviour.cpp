// Driver behaviour of the recording model: in-lane wander, corner cutting in junctions, tracks cut anywhere; seeded,
// in the lane frame, and never touching the truth.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "actseq/core/error.hpp"
#include "actseq/sim/driver_behaviour.hpp"
#include "actseq/sim/fake_simulator.hpp"
#include "actseq/sim/ground_truth.hpp"
#include "actseq/sim/noise.hpp"
#include "actseq/sim/run.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/test/map_builders.hpp"
#include "clean_tracks.hpp"

namespace actseq::sim {
namespace {

using test::CleanTrack;
using test::drive_route;

// A vehicle standing on `lane_id` at arc length `s_m` for `seconds`.
CleanTrack stand(const map::LaneGraph& graph, const std::string& id, const std::string& lane_id, double s_m,
                 double seconds) {
  CleanTrack out;
  out.track.id = id;
  const map::LaneIndex index = *graph.find(lane_id);
  const map::Lane& lane = graph.lane(index);
  const geometry::Point p = geometry::point_at(lane.centerline, lane.arc_length_m, s_m);
  for (int k = 0; k < static_cast<int>(std::lround(seconds * 10)); ++k) {
    out.track.samples.push_back({0.1 * k, p.x(), p.y()});
    out.lanes.push_back(index);
  }
  return out;
}

struct CleanScene {
  data::Scene scene;
  std::vector<TrackLanes> lanes;
  void add(CleanTrack t) {
    scene.tracks.push_back(std::move(t.track));
    lanes.push_back(std::move(t.lanes));
  }
};

DriverBehaviourParams wander_only() {
  DriverBehaviourParams p;
  p.cut_start_probability = 0;
  p.cut_end_probability = 0;
  p.corner_cut_fraction_min = p.corner_cut_fraction_max = 0;
  return p;
}

// Signed lateral offset of each recorded sample from its truth lane (+ = left), by timestamp.
std::vector<double> lateral_offsets(const map::LaneGraph& graph, const data::Track& recorded, const CleanTrack& clean) {
  std::vector<double> out;
  for (const data::TrackSample& s : recorded.samples) {
    const auto k = static_cast<std::size_t>(std::lround(s.t_s * 10));
    out.push_back(graph.project(*clean.lanes.at(k), {s.x_m, s.y_m}).d_m);
  }
  return out;
}

// One 6 km lane along +x: long enough for 300 s at 10 m/s.
//
//   (0,0) ================ long ================> (6000,0)
map::LaneGraph long_road() {
  map::LaneGraphBuilder builder;
  map::LaneSpec spec;
  spec.external_id = "long";
  spec.centerline = {{0, 0}, {6000, 0}};
  builder.add(spec);
  return std::move(builder).build();
}

// The whole offset is wander, along +y (the lane's normal).
TEST(DriverBehaviour, WanderIsASlowLateralOffsetWithTheDocumentedAmplitude) {
  const map::LaneGraph road = long_road();
  CleanScene clean;
  for (int i = 0; i < 200; ++i) clean.add(drive_route(road, fmt::format("v{}", i), {"long"}, 10));
  clean.add(stand(road, "parked", "long", 50, 60));
  const DriverBehaviourParams params = wander_only();
  const data::Scene driven = apply_driver_behaviour(clean.scene, clean.lanes, road, params, 17);
  ASSERT_EQ(driven.tracks.size(), 201u);
  double smallest_rms = 1e9, largest_rms = 0, largest_offset = 0, largest_step = 0, largest_along = 0;
  for (std::size_t i = 0; i < 200; ++i) {
    const data::Track& track = driven.tracks[i];
    const data::Track& truth = clean.scene.tracks[i];
    ASSERT_EQ(track.samples.size(), truth.samples.size());
    double sum2 = 0;
    for (std::size_t k = 0; k < track.samples.size(); ++k) {
      const data::TrackSample& s = track.samples[k];
      sum2 += s.y_m * s.y_m;
      largest_offset = std::max(largest_offset, std::abs(s.y_m));
      largest_along = std::max(largest_along, std::abs(s.x_m - truth.samples[k].x_m));
      if (k > 0) largest_step = std::max(largest_step, std::abs(s.y_m - track.samples[k - 1].y_m));
    }
    const double rms = std::sqrt(sum2 / static_cast<double>(track.samples.size()));
    smallest_rms = std::min(smallest_rms, rms);
    largest_rms = std::max(largest_rms, rms);
  }
  // Amplitude A in [0.2, 0.5] m has rms A / sqrt(2) = 0.14 .. 0.35 m (3 km of driving averages many wavelengths).
  EXPECT_GT(smallest_rms, 0.2 / std::sqrt(2.0) * 0.75);
  EXPECT_LT(smallest_rms, 0.2);
  EXPECT_LT(largest_rms, 0.5 / std::sqrt(2.0) * 1.25);
  EXPECT_GT(largest_rms, 0.3);
  EXPECT_LE(largest_offset, 0.5 * std::sqrt(3.0) + 1e-9);
  EXPECT_LT(largest_along, 1e-9);  // only along the lane normal
  // Slow: wavelengths of 80 m or more change the offset by at most sqrt(3) A 2 pi / 80 m = 0.068 m per metre.
  EXPECT_LT(largest_step, 0.07);
  // A car that stands still does not wander.
  const data::Track& parked = driven.tracks[200];
  for (const data::TrackSample& s : parked.samples) ASSERT_NEAR(s.y_m, parked.samples.front().y_m, 1e-12);
  EXPECT_NE(parked.samples.front().y_m, 0.0);
}

TEST(DriverBehaviour, SameSeedSameBytesAndATrackDoesNotDependOnTheOthers) {
  const map::LaneGraph x4 = test::four_way_intersection();
  CleanScene two;
  two.add(drive_route(x4, "car1", {"W_in", "W>N", "N_out"}, 8));
  two.add(drive_route(x4, "car2", {"S_in", "S>E", "E_out"}, 8));
  CleanScene one;
  one.add(drive_route(x4, "car1", {"W_in", "W>N", "N_out"}, 8));
  const DriverBehaviourParams params;  // defaults: everything on
  const data::Scene a = apply_driver_behaviour(two.scene, two.lanes, x4, params, 5);
  const data::Scene b = apply_driver_behaviour(two.scene, two.lanes, x4, params, 5);
  const data::Scene c = apply_driver_behaviour(two.scene, two.lanes, x4, params, 6);
  const data::Scene alone = apply_driver_behaviour(one.scene, one.lanes, x4, params, 5);
  ASSERT_EQ(a.tracks.size(), 2u);
  ASSERT_EQ(a.tracks[0].samples.size(), b.tracks[0].samples.size());
  for (std::size_t k = 0; k < a.tracks[0].samples.size(); ++k) {
    EXPECT_EQ(a.tracks[0].samples[k].x_m, b.tracks[0].samples[k].x_m);
    EXPECT_EQ(a.tracks[0].samples[k].y_m, b.tracks[0].samples[k].y_m);
    EXPECT_EQ(a.tracks[0].samples[k].x_m, alone.tracks[0].samples[k].x_m);
  }
  bool differs = a.tracks[0].samples.size() != c.tracks[0].samples.size();
  for (std::size_t k = 0; !differs && k < a.tracks[0].samples.size(); ++k)
    differs = a.tracks[0].samples[k].y_m != c.tracks[0].samples[k].y_m;
  EXPECT_TRUE(differs) << "another seed gave the same recording";
}

// Four-way junction (map_builders.hpp): W>N turns left, W>S right, W>E goes straight.
TEST(DriverBehaviour, CornerCutPullsTowardsTheInsideOfTheTurnAndIsZeroAtTheJunctionEnds) {
  const map::LaneGraph x4 = test::four_way_intersection();
  DriverBehaviourParams params;
  params.wander_amplitude_min_m = params.wander_amplitude_max_m = 0;
  params.cut_start_probability = params.cut_end_probability = 0;
  params.corner_cut_fraction_min = params.corner_cut_fraction_max = 0.3;
  params.smoothing_s = 0;
  for (const auto& [turn_lane, side] : std::vector<std::pair<std::string, double>>{{"W>N", 1.0}, {"W>S", -1.0}}) {
    SCOPED_TRACE(turn_lane);
    CleanScene clean;
    clean.add(drive_route(x4, "car", {"W_in", turn_lane, turn_lane == "W>N" ? "N_out" : "S_out"}, 5));
    const data::Scene driven = apply_driver_behaviour(clean.scene, clean.lanes, x4, params, 3);
    CleanTrack as_clean{clean.scene.tracks[0], clean.lanes[0]};
    const std::vector<double> d = lateral_offsets(x4, driven.tracks[0], as_clean);
    const map::Lane& lane = x4.lane(*x4.find(turn_lane));
    const double expected_peak = std::min(0.3 * sagitta_m(lane), params.corner_cut_max_m);
    ASSERT_GT(expected_peak, 0.3);
    double peak = 0;
    for (std::size_t k = 0; k < d.size(); ++k) {
      const map::Lane& on = x4.lane(*clean.lanes[0][k]);
      const double along =
          x4.project(on.index, {clean.scene.tracks[0].samples[k].x_m, clean.scene.tracks[0].samples[k].y_m}).s_m /
          on.length_m();
      if (!on.in_intersection) {
        EXPECT_NEAR(d[k], 0.0, 1e-9) << "offset outside the junction at sample " << k;
        continue;
      }
      EXPECT_GE(side * d[k], -1e-9) << "pulled towards the outside at sample " << k;
      if (along < 0.05 || along > 0.95) {
        EXPECT_LT(std::abs(d[k]), 0.2 * expected_peak) << "not ~0 at the ends";
      }
      peak = std::max(peak, side * d[k]);
    }
    EXPECT_NEAR(peak, expected_peak, 0.05 * expected_peak);
  }
  // Straight through the junction: nothing to cut.
  CleanScene straight;
  straight.add(drive_route(x4, "car", {"W_in", "W>E", "E_out"}, 5));
  const data::Scene driven = apply_driver_behaviour(straight.scene, straight.lanes, x4, params, 3);
  for (std::size_t k = 0; k < driven.tracks[0].samples.size(); ++k)
    EXPECT_NEAR(driven.tracks[0].samples[k].y_m, straight.scene.tracks[0].samples[k].y_m, 1e-9);
}

TEST(DriverBehaviour, TracksAreCutAtRandomTimesSomeStartingInsideTheJunction) {
  const map::LaneGraph x4 = test::four_way_intersection();
  CleanScene clean;
  for (int i = 0; i < 400; ++i) clean.add(drive_route(x4, fmt::format("v{}", i), {"W_in", "W>N", "N_out"}, 8));
  const std::size_t full = clean.scene.tracks[0].samples.size();
  DriverBehaviourReport report;
  const DriverBehaviourParams params;  // 0.3 / 0.3, at least 2 s left
  const data::Scene driven = apply_driver_behaviour(clean.scene, clean.lanes, x4, params, 9, &report);
  ASSERT_EQ(driven.tracks.size(), 400u);
  std::size_t cut_start = 0, cut_end = 0, starts_in_junction = 0, removed = 0;
  for (std::size_t i = 0; i < driven.tracks.size(); ++i) {
    const data::Track& track = driven.tracks[i];
    ASSERT_FALSE(track.samples.empty());
    EXPECT_GE(track.samples.back().t_s - track.samples.front().t_s, params.min_recorded_s - 1e-9);
    const auto first = static_cast<std::size_t>(std::lround(track.samples.front().t_s * 10));
    const auto last = static_cast<std::size_t>(std::lround(track.samples.back().t_s * 10));
    EXPECT_EQ(last - first + 1, track.samples.size()) << "a cut leaves one contiguous span";
    cut_start += first > 0;
    cut_end += last + 1 < full;
    removed += full - track.samples.size();
    starts_in_junction += x4.lane(*clean.lanes[i][first]).in_intersection;
  }
  EXPECT_NEAR(static_cast<double>(cut_start) / 400, 0.3, 0.06);
  EXPECT_NEAR(static_cast<double>(cut_end) / 400, 0.3, 0.06);
  EXPECT_EQ(report.tracks_cut_at_start, cut_start);
  EXPECT_EQ(report.tracks_cut_at_end, cut_end);
  EXPECT_EQ(report.samples_cut, removed);
  EXPECT_GT(starts_in_junction, 3u) << "no recording starts in the middle of the junction";
}

//   y=3.5   a1 ===============> b1 ===============>   (three_lane_corridor: the lane id flips at x = 100)
TEST(DriverBehaviour, NoJumpWhereTheLaneIdFlips) {
  const map::LaneGraph corridor = test::three_lane_corridor();
  CleanScene clean;
  for (int i = 0; i < 50; ++i) clean.add(drive_route(corridor, fmt::format("v{}", i), {"a1", "b1"}, 12));
  const data::Scene driven = apply_driver_behaviour(clean.scene, clean.lanes, corridor, wander_only(), 4);
  for (std::size_t i = 0; i < driven.tracks.size(); ++i) {
    const auto& rec = driven.tracks[i].samples;
    const auto& truth = clean.scene.tracks[i].samples;
    for (std::size_t k = 1; k < rec.size(); ++k) {
      // The recorded step differs from the true one by the wander's change over 1.2 m only (< 0.068 m per metre).
      const double dx = (rec[k].x_m - rec[k - 1].x_m) - (truth[k].x_m - truth[k - 1].x_m);
      const double dy = (rec[k].y_m - rec[k - 1].y_m) - (truth[k].y_m - truth[k - 1].y_m);
      ASSERT_LT(std::hypot(dx, dy), 0.1) << "track " << i << " sample " << k;
    }
  }
}

TEST(DriverBehaviour, TheTruthIsUnchangedAndDisabledMeansTheOldRecording) {
  // Recorded through the ground-truth recorder, as `sim run` does.
  const map::LaneGraph x4 = test::four_way_intersection();
  const CleanTrack route = drive_route(x4, "car", {"W_in", "W>N", "N_out"}, 8);
  FakeVehicle v;
  v.id = "car";
  v.info = {"car", "passenger", 0.0};  // zero length: the centre is the front, so the truth is the route
  for (std::size_t k = 0; k < route.track.samples.size(); ++k) {
    VehicleState s;
    s.front_m = {route.track.samples[k].x_m, route.track.samples[k].y_m};
    s.angle_deg = 90;
    s.speed_mps = 8;
    s.lane_id = x4.lane(*route.lanes[k]).external_id;
    v.states.push_back(s);
  }
  FakeSimulator fake({v});
  fake.start(SimulatorConfig{});
  GroundTruthRecorder recorder(x4, 0.1);
  for (std::size_t k = 0; k < route.track.samples.size(); ++k) {
    fake.step();
    recorder.observe(fake);
  }
  const GroundTruth truth = std::move(recorder).finish();
  const std::string truth_before = format_truth_csv(truth);
  const data::Scene clean = truth.as_scene("x4");
  NoiseParams realistic;
  realistic.driver.cut_start_probability = realistic.driver.cut_end_probability = 1;  // certainly cut
  NoiseReport report;
  const data::Scene recording = make_recording(clean, truth_lanes(truth, x4), x4, realistic, 1, &report);
  EXPECT_EQ(format_truth_csv(truth), truth_before);
  ASSERT_EQ(recording.tracks.size(), 1u);
  EXPECT_LT(recording.tracks[0].samples.size(), clean.tracks[0].samples.size());
  EXPECT_EQ(report.driver.tracks_cut_at_start, 1u);
  EXPECT_EQ(report.samples_in + report.driver.samples_cut, truth.sample_count());

  // Switched off: exactly the detector-noise recording of before.
  NoiseParams old = realistic;
  old.driver.enabled = false;
  const data::Scene plain = make_recording(clean, truth_lanes(truth, x4), x4, old, 1);
  const data::Scene noise_only = apply_noise(clean, old, 1);
  ASSERT_EQ(plain.tracks[0].samples.size(), noise_only.tracks[0].samples.size());
  for (std::size_t k = 0; k < plain.tracks[0].samples.size(); ++k)
    ASSERT_EQ(plain.tracks[0].samples[k].x_m, noise_only.tracks[0].samples[k].x_m);
}

TEST(DriverBehaviour, BadParametersAndLaneListsAreErrorsNamingWhatIsWrong) {
  const map::LaneGraph road = test::straight_road();
  CleanScene clean;
  clean.add(stand(road, "v", "a", 10, 5));
  const auto message = [&](const DriverBehaviourParams& p) {
    try {
      apply_driver_behaviour(clean.scene, clean.lanes, road, p, 1);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  DriverBehaviourParams p;
  p.wander_amplitude_max_m = 0.1;  // below the min
  EXPECT_NE(message(p).find("wander_amplitude_max_m"), std::string::npos) << message(p);
  p = {};
  p.cut_end_probability = 1.5;
  EXPECT_NE(message(p).find("cut_end_probability"), std::string::npos) << message(p);
  p = {};
  p.wander_wavelength_min_m = 0;
  EXPECT_NE(message(p).find("wander_wavelength_min_m"), std::string::npos) << message(p);

  std::vector<TrackLanes> short_lanes = clean.lanes;
  short_lanes[0].pop_back();
  EXPECT_THROW(apply_driver_behaviour(clean.scene, short_lanes, road, {}, 1), Error);

  DriverBehaviourParams q;
  apply_driver_behaviour_override(q, "wander_amplitude_max_m=0.4");
  EXPECT_EQ(q.wander_amplitude_max_m, 0.4);
  apply_driver_behaviour_override(q, "enabled=false");
  EXPECT_FALSE(q.enabled);
  try {
    apply_driver_behaviour_override(q, "wander_amplitud=0.4");
    FAIL() << "unknown key accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'wander_amplitud'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(apply_driver_behaviour_override(q, "smoothing_s=fast"), ConfigError);
  EXPECT_THROW(apply_driver_behaviour_override(q, "enabled=1"), ConfigError);
}

TEST(DriverBehaviour, ScenarioJsonSetsItAndRejectsUnknownKeys) {
  const std::string base = R"({"name": "s", "duration_s": 10, "network": {"netgenerate": ["--grid"]},
    "vehicle_types": [{"id": "car"}], "random_trips": {"period_s": 1})";
  const Scenario defaults = parse_scenario(base + "}", "s.json", ".");
  EXPECT_TRUE(defaults.driver_behaviour.enabled);
  const Scenario off = parse_scenario(
      base + R"(, "driver_behaviour": {"enabled": false, "wander_amplitude_max_m": 0.3}})", "s.json", ".");
  EXPECT_FALSE(off.driver_behaviour.enabled);
  EXPECT_EQ(off.driver_behaviour.wander_amplitude_max_m, 0.3);
  try {
    parse_scenario(base + R"(, "driver_behaviour": {"wobble": 1}})", "s.json", ".");
    FAIL() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("driver_behaviour.wobble"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_scenario(base + R"(, "driver_behaviour": {"cut_start_probability": 2}})", "s.json", "."),
               InputError);
}

}  // namespace
}  // namespace actseq::sim
