// The realistic recording through the labeler: a car that only keeps its lane, wandering inside it, never gets a
// lane change, neither on its whole track nor on any 5 s window (issue #9: no partial change from in-lane drift).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "actseq/labeler/labeler.hpp"
#include "actseq/sim/driver_behaviour.hpp"
#include "actseq/sim/noise.hpp"
#include "actseq/test/map_builders.hpp"

namespace actseq::sim {
namespace {

// Lane keeping on the middle lane of the corridor, a1 then b1, at `speed_mps`:
//
//   y=7.0   a2 ===============> b2 ===============>
//   y=3.5   a1 ====== car ====> b1 ===============>
//   y=0.0   a0 ===============> b0 ===============>
//           x=0               x=100              x=200
struct LaneKeeping {
  data::Scene scene;
  std::vector<TrackLanes> lanes;
};
LaneKeeping lane_keeping(const map::LaneGraph& corridor, int cars, double speed_mps) {
  LaneKeeping out;
  for (int i = 0; i < cars; ++i) {
    data::Track track;
    track.id = fmt::format("keeper{}", i);
    TrackLanes lanes;
    double t = 0;
    for (const char* id : {"a1", "b1"}) {
      const map::Lane& lane = corridor.lane(*corridor.find(id));
      for (double s = 0; s < lane.length_m(); s += speed_mps * 0.1, t += 0.1) {
        const geometry::Point p = geometry::point_at(lane.centerline, lane.arc_length_m, s);
        track.samples.push_back({t, p.x(), p.y()});
        lanes.push_back(lane.index);
      }
    }
    out.scene.tracks.push_back(std::move(track));
    out.lanes.push_back(std::move(lanes));
  }
  return out;
}

// ll / lr steps the labeler gives the whole tracks and every 5 s window (each labeled on its own, every 1 s).
struct LaneChangeCalls {
  std::size_t tracks_with_change = 0;
  std::size_t windows_with_change = 0;
  std::size_t windows = 0;
  std::string first;  // which track / window, for the failure message
};
LaneChangeCalls lane_change_calls(const map::LaneGraph& graph, const data::Scene& recording) {
  const labeler::LabelerParams params;
  LaneChangeCalls calls;
  const auto has_change = [](const labeler::TrackLabels& labels) {
    for (const labeler::LabeledStep& step : labels.steps)
      if (step.action && data::is_lane_change(*step.action)) return true;
    return false;
  };
  for (const data::Track& track : recording.tracks) {
    if (has_change(labeler::label_track(graph, track, params))) {
      ++calls.tracks_with_change;
      if (calls.first.empty()) calls.first = track.id + " (whole track)";
    }
    for (std::size_t start = 0; start + 50 <= track.samples.size(); start += 10) {
      data::Track window{track.id,
                         track.type,
                         {track.samples.begin() + static_cast<std::ptrdiff_t>(start),
                          track.samples.begin() + static_cast<std::ptrdiff_t>(start + 50)}};
      ++calls.windows;
      if (has_change(labeler::label_track(graph, window, params))) {
        ++calls.windows_with_change;
        if (calls.first.empty())
          calls.first = fmt::format("{} window from t={:.1f} s", track.id, window.samples[0].t_s);
      }
    }
  }
  return calls;
}

// The wander at the top of its documented range (amplitude 0.5 m), tracks cut anywhere as by default.
NoiseParams strong_wander() {
  NoiseParams p;
  p.driver.wander_amplitude_min_m = p.driver.wander_amplitude_max_m = 0.5;
  return p;
}

TEST(RealisticRecordingLabels, WanderOnlyLaneKeepingGetsNoLaneChange) {
  const map::LaneGraph corridor = test::three_lane_corridor(0.3);
  const LaneKeeping keeping = lane_keeping(corridor, 40, 8);
  NoiseParams wander_only = strong_wander();
  wander_only.position_sigma_m = wander_only.bias_sigma_m = wander_only.drop_probability = 0;
  const data::Scene recording = make_recording(keeping.scene, keeping.lanes, corridor, wander_only, 21);
  const LaneChangeCalls calls = lane_change_calls(corridor, recording);
  ASSERT_GT(calls.windows, 500u);
  EXPECT_EQ(calls.tracks_with_change, 0u) << calls.first;
  EXPECT_EQ(calls.windows_with_change, 0u) << calls.first << " (of " << calls.windows << " windows)";
}

TEST(RealisticRecordingLabels, WanderingLaneKeepingAtDetectorNoiseGetsNoLaneChange) {
  // With actions.partial_min_offset_m at 0.25 m (before issue #9), 5 of these 544 windows got ll/lr.
  const map::LaneGraph corridor = test::three_lane_corridor(0.3);
  const LaneKeeping keeping = lane_keeping(corridor, 40, 8);
  const data::Scene recording = make_recording(keeping.scene, keeping.lanes, corridor, strong_wander(), 22);
  const LaneChangeCalls calls = lane_change_calls(corridor, recording);
  ASSERT_GT(calls.windows, 500u);
  EXPECT_EQ(calls.tracks_with_change, 0u) << calls.first;
  EXPECT_EQ(calls.windows_with_change, 0u) << calls.first << " (of " << calls.windows << " windows)";
}

}  // namespace
}  // namespace actseq::sim
