// The online recording (one sample at a time, as a replay needs it) is the recording model: the detector noise bit
// for bit, and the driver behaviour's offsets wherever the trailing average equals the centred one.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/map/geometry.hpp"
#include "actseq/sim/driver_behaviour.hpp"
#include "actseq/sim/noise.hpp"
#include "actseq/sim/online_recording.hpp"
#include "actseq/test/map_builders.hpp"
#include "clean_tracks.hpp"

namespace actseq::sim {
namespace {

using test::CleanTrack;
using test::drive_route;

// The online recording of every track, fed step by step (all tracks share the clock, as in a simulation).
data::Scene record_online(const map::LaneGraph& graph, const std::vector<CleanTrack>& tracks, const NoiseParams& params,
                          std::uint64_t seed) {
  OnlineRecorder recorder(graph, params, seed);
  data::Scene out;
  for (const CleanTrack& t : tracks) out.tracks.push_back({t.track.id, t.track.type, {}});
  std::size_t longest = 0;
  for (const CleanTrack& t : tracks) longest = std::max(longest, t.track.samples.size());
  for (std::size_t step = 0; step < longest; ++step)
    for (std::size_t k = 0; k < tracks.size(); ++k) {
      if (step >= tracks[k].track.samples.size()) continue;
      if (auto s = recorder.record(tracks[k].track.id, tracks[k].track.samples[step], tracks[k].lanes[step]))
        out.tracks[k].samples.push_back(*s);
    }
  return out;
}

//   W_in ----> box (W>N turns left) ----> N_out: a junction, so the corner cut is exercised too.
std::vector<CleanTrack> junction_traffic(const map::LaneGraph& x4) {
  return {drive_route(x4, "car1", {"W_in", "W>N", "N_out"}, 8), drive_route(x4, "car2", {"S_in", "S>E", "E_out"}, 6)};
}

TEST(OnlineRecording, DetectorNoiseIsApplyNoiseBitForBit) {
  const map::LaneGraph x4 = test::four_way_intersection();
  const std::vector<CleanTrack> tracks = junction_traffic(x4);
  NoiseParams params;
  params.driver.enabled = false;
  data::Scene clean;
  for (const CleanTrack& t : tracks) clean.tracks.push_back(t.track);
  const data::Scene offline = apply_noise(clean, params, 7);
  const data::Scene online = record_online(x4, tracks, params, 7);
  ASSERT_EQ(online.tracks.size(), offline.tracks.size());
  for (std::size_t k = 0; k < online.tracks.size(); ++k) {
    ASSERT_EQ(online.tracks[k].samples.size(), offline.tracks[k].samples.size());
    for (std::size_t i = 0; i < online.tracks[k].samples.size(); ++i) {
      EXPECT_EQ(online.tracks[k].samples[i].t_s, offline.tracks[k].samples[i].t_s);
      EXPECT_EQ(online.tracks[k].samples[i].x_m, offline.tracks[k].samples[i].x_m);
      EXPECT_EQ(online.tracks[k].samples[i].y_m, offline.tracks[k].samples[i].y_m);
    }
  }
}

TEST(OnlineRecording, DriverBehaviourWithoutSmoothingOrCutsIsTheRecordingModel) {
  // With no averaging and no cuts, the centred and the trailing model are the same model.
  const map::LaneGraph x4 = test::four_way_intersection();
  const std::vector<CleanTrack> tracks = junction_traffic(x4);
  NoiseParams params;
  params.driver.smoothing_s = 0;
  params.driver.cut_start_probability = 0;
  params.driver.cut_end_probability = 0;
  params.driver.corner_cut_fraction_min = 0.4;  // a visible corner cut
  data::Scene clean;
  std::vector<TrackLanes> lanes;
  for (const CleanTrack& t : tracks) {
    clean.tracks.push_back(t.track);
    lanes.push_back(t.lanes);
  }
  const data::Scene offline = make_recording(clean, lanes, x4, params, 11);
  const data::Scene online = record_online(x4, tracks, params, 11);
  ASSERT_EQ(online.tracks.size(), offline.tracks.size());
  double largest_offset_m = 0;
  for (std::size_t k = 0; k < online.tracks.size(); ++k) {
    ASSERT_EQ(online.tracks[k].samples.size(), offline.tracks[k].samples.size());
    for (std::size_t i = 0; i < online.tracks[k].samples.size(); ++i) {
      EXPECT_NEAR(online.tracks[k].samples[i].x_m, offline.tracks[k].samples[i].x_m, 1e-9);
      EXPECT_NEAR(online.tracks[k].samples[i].y_m, offline.tracks[k].samples[i].y_m, 1e-9);
    }
  }
  // The driver offsets are really there (not two copies of the plain noise).
  NoiseParams detector_only = params;
  detector_only.driver.enabled = false;
  const data::Scene plain = record_online(x4, tracks, detector_only, 11);
  for (std::size_t i = 0; i < plain.tracks[0].samples.size(); ++i)
    largest_offset_m =
        std::max(largest_offset_m, std::hypot(online.tracks[0].samples[i].x_m - plain.tracks[0].samples[i].x_m,
                                              online.tracks[0].samples[i].y_m - plain.tracks[0].samples[i].y_m));
  EXPECT_GT(largest_offset_m, 0.2);
}

TEST(OnlineRecording, ASampleDependsOnPastSamplesOnly) {
  // The sample at t is the same whether or not later samples follow.
  const map::LaneGraph x4 = test::four_way_intersection();
  std::vector<CleanTrack> tracks = junction_traffic(x4);
  const NoiseParams params;  // defaults: 1 s averaging
  const data::Scene full = record_online(x4, tracks, params, 3);
  std::vector<CleanTrack> cut = tracks;
  cut[0].track.samples.resize(60);
  cut[0].lanes.resize(60);
  const data::Scene prefix = record_online(x4, cut, params, 3);
  ASSERT_LE(prefix.tracks[0].samples.size(), full.tracks[0].samples.size());
  for (std::size_t i = 0; i < prefix.tracks[0].samples.size(); ++i) {
    EXPECT_EQ(prefix.tracks[0].samples[i].x_m, full.tracks[0].samples[i].x_m);
    EXPECT_EQ(prefix.tracks[0].samples[i].y_m, full.tracks[0].samples[i].y_m);
  }
}

TEST(OnlineRecording, RefusesTimeGoingBackwards) {
  const map::LaneGraph road = test::straight_road();
  OnlineRecorder recorder(road, NoiseParams{}, 1);
  (void)recorder.record("a", {1.0, 0, 0}, std::nullopt);
  EXPECT_THROW((void)recorder.record("a", {1.0, 1, 0}, std::nullopt), Error);
  EXPECT_NO_THROW((void)recorder.record("b", {0.5, 1, 0}, std::nullopt));  // another vehicle has its own clock
}

}  // namespace
}  // namespace actseq::sim
