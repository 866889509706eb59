// Windowing: the 10 Hz grid, candidate windows, gaps, resampling, and that no future sample reaches an input.
#include <gtest/gtest.h>

#include <cmath>

#include "actseq/core/error.hpp"
#include "actseq/data/window.hpp"

namespace actseq::data {
namespace {

// A straight track at 10 m/s, one sample per `dt_s` from t=`start_s`, with a few milliseconds of timestamp
// jitter as detector tracks have.
Track straight_track(const std::string& id, double start_s, int count, double dt_s = 0.1, double jitter_s = 0.003) {
  Track track{id, ObjectType::others, {}};
  for (int i = 0; i < count; ++i) {
    const double t = start_s + i * dt_s + ((i % 3) - 1) * jitter_s;
    track.samples.push_back({t, 10.0 * (t - start_s), 5.0});
  }
  return track;
}

// What the labeler's smoother gives, standing in for it: finite-difference velocity over the samples it gets.
std::vector<TimedState> smooth(std::span<const TrackSample> samples) {
  std::vector<TimedState> out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = i == 0 ? std::min<std::size_t>(1, samples.size() - 1) : i;
    const double dt = samples[b].t_s - samples[a].t_s;
    out.push_back({samples[i].t_s, samples[i].x_m, samples[i].y_m, dt > 0 ? (samples[b].x_m - samples[a].x_m) / dt : 0,
                   dt > 0 ? (samples[b].y_m - samples[a].y_m) / dt : 0});
  }
  return out;
}

// The pipeline's path from a scene to a sample, with `smooth` for the smoother and every future label cruise.
Sample sample_from(const Scene& scene, std::size_t target, double t0, const WindowSpec& spec) {
  WindowContent window;
  window.scene = scene.source;
  window.map_key = "PIT.xml";
  window.t0_s = t0;
  window.target = target;
  for (const Track& track : scene.tracks)
    window.agents.push_back({track.id, track.type, smooth(observed_part(track, t0, spec))});
  const auto target_samples = window_samples(scene.tracks[target], t0, spec);
  window.target_window_samples.assign(target_samples.begin(), target_samples.end());
  window.future_labels.assign(spec.future_steps, Action::cruise);
  return assemble_sample(window, spec);
}

TEST(WindowGrid, ObservedStepsEndAtT0AndFutureStepsFollow) {
  const WindowSpec spec;
  const std::vector<double> observed = observed_grid(spec, 50.0);
  const std::vector<double> future = future_grid(spec, 50.0);
  ASSERT_EQ(observed.size(), 20u);
  ASSERT_EQ(future.size(), 30u);
  EXPECT_NEAR(observed.front(), 48.1, 1e-9);
  EXPECT_DOUBLE_EQ(observed.back(), 50.0);
  EXPECT_NEAR(future.front(), 50.1, 1e-9);
  EXPECT_NEAR(future.back(), 53.0, 1e-9);
}

TEST(WindowGrid, InvalidSpecIsRejected) {
  WindowSpec spec;
  spec.max_gap_s = 0.05;
  EXPECT_THROW(spec.validate(), ConfigError);
}

TEST(CandidateWindows, ArgoverseFiveSecondTrackHasOneWindowAtItsTwentiethSample) {
  const Track track = straight_track("agent", 315969629.0, 50);
  const std::vector<double> t0s = candidate_t0s(track, WindowSpec{});
  ASSERT_EQ(t0s.size(), 1u);
  EXPECT_DOUBLE_EQ(t0s[0], track.samples[19].t_s);
}

TEST(CandidateWindows, LongTrackGetsOneWindowPerStride) {
  const Track track = straight_track("car", 0.0, 100, 0.1, 0.0);  // 9.9 s
  WindowSpec spec;
  spec.stride_steps = 10;
  const std::vector<double> t0s = candidate_t0s(track, spec);
  // t0 from 1.9 s, every 1 s, while t0 + 3 s <= 9.9 s: 1.9, 2.9, ..., 6.9.
  ASSERT_EQ(t0s.size(), 6u);
  for (std::size_t i = 0; i < t0s.size(); ++i) EXPECT_NEAR(t0s[i], 1.9 + static_cast<double>(i), 1e-9);
}

TEST(CandidateWindows, TrackShorterThanAWindowHasNone) {
  EXPECT_TRUE(candidate_t0s(straight_track("short", 0.0, 40), WindowSpec{}).empty());
}

TEST(TargetWindow, GapOverThreeTenthsOfASecondSkipsTheWindow) {
  const WindowSpec spec;
  Track track = straight_track("car", 0.0, 60, 0.1, 0.0);
  const double t0 = 2.0;
  EXPECT_EQ(check_target_window(track, t0, spec), std::nullopt);
  // Drop the samples at 3.1 .. 3.4 s: a 0.5 s gap in the future part.
  std::erase_if(track.samples, [](const TrackSample& s) { return s.t_s > 3.05 && s.t_s < 3.45; });
  EXPECT_EQ(check_target_window(track, t0, spec), WindowSkip::gap);
  EXPECT_EQ(skip_reason(WindowSkip::gap, spec), "gap over 0.3 s in the target track");
}

TEST(TargetWindow, GapOfExactlyTheLimitIsKept) {
  Track track = straight_track("car", 0.0, 60, 0.1, 0.0);
  std::erase_if(track.samples, [](const TrackSample& s) { return s.t_s > 1.05 && s.t_s < 1.25; });  // 1.0 -> 1.3
  EXPECT_EQ(check_target_window(track, 2.0, WindowSpec{}), std::nullopt);
}

TEST(TargetWindow, TrackEndingBeforeTheHorizonIsNotCovered) {
  const Track track = straight_track("car", 0.0, 40, 0.1, 0.0);  // ends at 3.9 s
  EXPECT_EQ(check_target_window(track, 1.9, WindowSpec{}), WindowSkip::not_covered);
}

TEST(Resample, InterpolatesLinearlyAndLeavesLongGapsAbsent) {
  const std::vector<TrackSample> samples = {{0.0, 0.0, 0.0}, {0.1, 1.0, 0.0}, {0.2, 2.0, 2.0}, {0.7, 7.0, 2.0}};
  const std::vector<double> grid = {0.05, 0.15, 0.3, 0.74, 0.8};
  const auto out = resample(std::span(samples), std::span(grid), WindowSpec{});
  ASSERT_TRUE(out[0] && out[1]);
  EXPECT_NEAR(out[0]->x_m, 0.5, 1e-12);
  EXPECT_NEAR(out[1]->x_m, 1.5, 1e-12);
  EXPECT_NEAR(out[1]->y_m, 1.0, 1e-12);
  EXPECT_FALSE(out[2]) << "0.2 -> 0.7 s is a 0.5 s gap";
  ASSERT_TRUE(out[3]) << "within the edge tolerance of the last sample";
  EXPECT_DOUBLE_EQ(out[3]->x_m, 7.0);
  EXPECT_FALSE(out[4]);
}

TEST(Resample, RejectsUnorderedTimes) {
  const std::vector<TrackSample> samples = {{0.1, 0, 0}, {0.1, 1, 0}};
  const std::vector<double> grid = {0.1};
  EXPECT_THROW(resample(std::span(samples), std::span(grid), WindowSpec{}), InputError);
}

TEST(LabelsOnGrid, TakesTheNearestSampleEarlierOnTies) {
  const std::vector<double> times = {0.0, 0.1, 0.2};
  const std::vector<Action> labels = {Action::cruise, Action::change_left, Action::cruise};
  const std::vector<double> grid = {0.04, 0.05, 0.16, 0.5};
  EXPECT_EQ(labels_on_grid(times, labels, grid),
            (std::vector<Action>{Action::cruise, Action::cruise, Action::cruise, Action::cruise}));
  const std::vector<double> grid2 = {0.07, 0.1, 0.14};
  EXPECT_EQ(labels_on_grid(times, labels, grid2),
            (std::vector<Action>{Action::change_left, Action::change_left, Action::change_left}));
}

TEST(NoFutureInInputs, ObservedPartEndsAtT0) {
  const Track track = straight_track("car", 0.0, 60, 0.1, 0.0);
  const double t0 = track.samples[25].t_s;
  const auto observed = observed_part(track, t0, WindowSpec{});
  ASSERT_FALSE(observed.empty());
  EXPECT_DOUBLE_EQ(observed.back().t_s, t0);
  EXPECT_NEAR(observed.front().t_s, t0 - 1.9, 1e-9);
  for (const TrackSample& s : observed) EXPECT_LE(s.t_s, t0);
}

TEST(NoFutureInInputs, ChangingEveryTracksFutureLeavesTheInputsUnchanged) {
  const WindowSpec spec;
  Scene scene{"scene.csv", "PIT", {straight_track("target", 0.0, 50), straight_track("other", -1.0, 70)}};
  scene.tracks[0].type = ObjectType::agent;
  const double t0 = candidate_t0s(scene.tracks[0], spec).at(0);
  const Sample before = sample_from(scene, 0, t0, spec);

  Scene swerved = scene;  // everyone swerves after t0
  for (Track& track : swerved.tracks)
    for (TrackSample& s : track.samples)
      if (s.t_s > t0) s.y_m += 4.0 * (s.t_s - t0);
  const Sample after = sample_from(swerved, 0, t0, spec);

  EXPECT_EQ(after.agents, before.agents);
  EXPECT_EQ(after.origin_x_m, before.origin_x_m);
  EXPECT_EQ(after.origin_y_m, before.origin_y_m);
  EXPECT_NE(after.future_positions, before.future_positions) << "the future is an output, and it did change";
}

TEST(NoFutureInInputs, AStateAfterT0IsRefused) {
  const WindowSpec spec;
  const Track track = straight_track("target", 0.0, 50, 0.1, 0.0);
  const double t0 = track.samples[19].t_s;
  WindowContent window;
  window.scene = "scene.csv";
  window.map_key = "PIT.xml";
  window.t0_s = t0;
  const auto leaked = window_samples(track, t0, spec);  // the whole window, future included
  window.agents.push_back({"target", ObjectType::agent, smooth(leaked)});
  window.target_window_samples.assign(leaked.begin(), leaked.end());
  window.future_labels.assign(30, Action::cruise);
  try {
    assemble_sample(window, spec);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("future in inputs"), std::string::npos) << e.what();
  }
}

TEST(AssembleSample, PositionsAreRelativeToTheTargetAtT0AndAbsentAgentsAreDropped) {
  const WindowSpec spec;
  Scene scene{"scene.csv",
              "PIT",
              {straight_track("target", 0.0, 50, 0.1, 0.0), straight_track("gone", -5.0, 20, 0.1, 0.0),
               straight_track("late", 1.5, 40, 0.1, 0.0)}};
  const double t0 = scene.tracks[0].samples[19].t_s;
  const Sample sample = sample_from(scene, 0, t0, spec);
  ASSERT_EQ(sample.agents.size(), 2u) << "'gone' ended before the window";
  EXPECT_EQ(sample.target_agent().id, "target");
  EXPECT_EQ(sample.agents[1].id, "late");
  EXPECT_DOUBLE_EQ(sample.origin_x_m, 19.0);
  const AgentState now = *sample.target_agent().observed.back();
  EXPECT_FLOAT_EQ(now.x_m, 0.0f);
  EXPECT_NEAR(now.vx_mps, 10.0f, 1e-4);
  EXPECT_NEAR(sample.target_agent().observed.front()->x_m, -19.0f, 1e-4);
  // "late" starts at 1.5 s: absent at observed steps before it (grid 0.0 .. 1.4 s), present from 1.5 s.
  EXPECT_FALSE(sample.agents[1].observed[14]);
  ASSERT_TRUE(sample.agents[1].observed[15]);
  EXPECT_NEAR(sample.agents[1].observed[19]->x_m, 4.0f - 19.0f, 1e-4);
  EXPECT_NEAR(sample.future_positions.back().x_m, 30.0f, 1e-4);
}

TEST(AssembleSample, TargetMissingInTheFutureIsAnError) {
  const WindowSpec spec;
  const Scene scene{"scene.csv", "PIT", {straight_track("target", 0.0, 40, 0.1, 0.0)}};
  EXPECT_THROW(sample_from(scene, 0, scene.tracks[0].samples[19].t_s, spec), InputError);
}

}  // namespace
}  // namespace actseq::data
