// Ego metrics on hand-made speed and gap series: hard braking counted as events, not steps; time gaps only while
// moving; travel time only when the ego arrived; time-to-collision only while closing in; comfort over 0.5 s;
// collisions as episodes.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/replay/ego_metrics.hpp"

namespace actseq::replay {
namespace {

// 10 Hz samples from t = 5 s with the given speeds and a leader `gap_m` ahead (no leader where gap < 0).
std::vector<EgoSample> series(const std::vector<double>& speeds, const std::vector<double>& gaps = {}) {
  std::vector<EgoSample> out;
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    EgoSample s;
    s.t_s = 5.0 + 0.1 * static_cast<double>(k);
    s.speed_mps = speeds[k];
    if (k < gaps.size() && gaps[k] >= 0) s.leader_gap_m = gaps[k];
    out.push_back(s);
  }
  return out;
}

TEST(EgoMetrics, OneLongHardBrakingIsOneEventTwoSeparateAreTwo) {
  // 10 m/s, then -5 m/s^2 for 5 steps (one event), cruise, then -4 m/s^2 for 2 steps, then -2 m/s^2 (not hard).
  const std::vector<double> speeds{10, 10, 9.5, 9.0, 8.5, 8.0, 7.5, 7.5, 7.5, 7.1, 6.7, 6.5, 6.3, 6.3};
  const EgoMetrics m = compute_ego_metrics(series(speeds), std::nullopt);
  EXPECT_EQ(m.hard_braking_events, 2U);
  EXPECT_NEAR(m.strongest_deceleration_mps2, 5.0, 1e-9);
  EXPECT_FALSE(m.travel_time_s.has_value());
  EXPECT_FALSE(m.min_time_gap_s.has_value());  // never had a leader
}

TEST(EgoMetrics, BrakingBelowTheThresholdIsNotHard) {
  const std::vector<double> speeds{10, 9.75, 9.5, 9.25};  // -2.5 m/s^2
  EXPECT_EQ(compute_ego_metrics(series(speeds), std::nullopt).hard_braking_events, 0U);
  EgoMetricsParams strict;
  strict.hard_braking_mps2 = 2.4;
  EXPECT_EQ(compute_ego_metrics(series(speeds), std::nullopt, {}, strict).hard_braking_events, 1U);
}

TEST(EgoMetrics, MinimumTimeGapIgnoresAStoppedEgo) {
  // 10 m/s 15 m behind (1.5 s), then 8 m/s 6 m behind (0.75 s), then stopped 1 m behind a queued car.
  const std::vector<double> speeds{10, 10, 8, 8, 0.5, 0};
  const std::vector<double> gaps{15, 15, 6, 6, 1, 1};
  const EgoMetrics m = compute_ego_metrics(series(speeds, gaps), 30.0);
  ASSERT_TRUE(m.min_time_gap_s.has_value());
  EXPECT_NEAR(*m.min_time_gap_s, 0.75, 1e-9);
  EXPECT_NEAR(m.time_below_short_gap_s, 0.2, 1e-9);  // two steps below 1 s while moving
  ASSERT_TRUE(m.travel_time_s.has_value());
  EXPECT_NEAR(*m.travel_time_s, 25.0, 1e-9);  // from the first sample at 5 s
}

TEST(EgoMetrics, TimeGapAfterACutInIsWatchedForThreeSeconds) {
  // 10 m/s throughout; a car cuts in at 6 s 12 m ahead (1.2 s) and drifts away; much later the ego follows closely.
  std::vector<double> speeds(100, 10.0);
  std::vector<double> gaps(100, -1.0);
  for (std::size_t k = 10; k < 100; ++k) gaps[k] = 12.0 + 0.2 * static_cast<double>(k - 10);
  for (std::size_t k = 80; k < 100; ++k) gaps[k] = 9.0;
  const std::vector<double> cut_ins{6.0};
  const EgoMetrics m = compute_ego_metrics(series(speeds, gaps), std::nullopt, cut_ins);
  ASSERT_TRUE(m.min_time_gap_after_cut_in_s.has_value());
  EXPECT_NEAR(*m.min_time_gap_after_cut_in_s, 1.2, 1e-9);
  EXPECT_NEAR(*m.min_time_gap_s, 0.9, 1e-9);  // overall: the close following later
  EXPECT_FALSE(compute_ego_metrics(series(speeds, gaps), std::nullopt).min_time_gap_after_cut_in_s.has_value());
}

TEST(EgoMetrics, TimeBelowOneSecondAfterACutInCountsOnlyTheThreeSecondsAfterIt) {
  // 10 m/s; a car cuts in at 6 s 6 m ahead (0.6 s) and drifts away at 2 m/s: below 1 s for 2 s. At 12 s the ego
  // closes up to 8 m (0.8 s) for 2 s more, with no cut-in: that counts in the run's time below 1 s only.
  std::vector<double> speeds(100, 10.0);
  std::vector<double> gaps(100, -1.0);
  for (std::size_t k = 10; k < 100; ++k) gaps[k] = 6.0 + 0.2 * static_cast<double>(k - 10);
  for (std::size_t k = 70; k < 90; ++k) gaps[k] = 8.0;
  const std::vector<double> cut_ins{6.0};
  const EgoMetrics m = compute_ego_metrics(series(speeds, gaps), std::nullopt, cut_ins);
  EXPECT_NEAR(m.time_below_short_gap_after_cut_in_s, 2.0, 1e-9);
  EXPECT_NEAR(m.time_below_short_gap_s, 4.0, 1e-9);
  EXPECT_EQ(compute_ego_metrics(series(speeds, gaps), std::nullopt).time_below_short_gap_after_cut_in_s, 0.0);
}

TEST(EgoMetrics, HardBrakingNearACutInIsCountedApart) {
  // Hard braking at 5.5 s (0.5 s before a cut-in at 6 s: SUMO reacts to the car moving over) and at 12 s (no cut-in).
  std::vector<double> speeds(100, 12.0);
  for (std::size_t k = 5; k < 100; ++k) speeds[k] = 11.5;
  for (std::size_t k = 70; k < 100; ++k) speeds[k] = 11.0;
  const std::vector<double> cut_ins{6.0};
  const EgoMetrics m = compute_ego_metrics(series(speeds), std::nullopt, cut_ins);
  EXPECT_EQ(m.hard_braking_events, 2U);
  EXPECT_EQ(m.hard_braking_at_cut_ins, 1U);
}

TEST(EgoMetrics, NoAccelerationAcrossAGapInTheSeries) {
  // A teleport: 10 m/s, then 2 s later 2 m/s. Not a braking event.
  std::vector<EgoSample> s = series({10, 10});
  s.push_back({7.1, 2.0, std::nullopt, std::nullopt, false});
  s.push_back({7.2, 2.0, std::nullopt, std::nullopt, false});
  EXPECT_EQ(compute_ego_metrics(s, std::nullopt).hard_braking_events, 0U);
}

TEST(EgoMetrics, TimeToCollisionCountsOnlyWhileClosingIn) {
  // 10 m/s behind a leader: at 8 m/s 20 m ahead (TTC 10 s), then at 4 m/s 6 m ahead (TTC 1 s, 3 steps), then a
  // leader faster than the ego 2 m ahead (no closing in: no TTC), then the 1 s case again (a second conflict).
  std::vector<EgoSample> s = series(std::vector<double>(10, 10.0));
  const auto lead = [&](std::size_t k, double gap_m, double speed_mps) {
    s[k].leader_gap_m = gap_m;
    s[k].leader_speed_mps = speed_mps;
  };
  lead(0, 20, 8);
  for (std::size_t k = 1; k <= 3; ++k) lead(k, 6, 4);
  lead(4, 2, 12);
  lead(5, 6, 4);
  const EgoMetrics m = compute_ego_metrics(s, std::nullopt);
  ASSERT_TRUE(m.min_ttc_s.has_value());
  EXPECT_NEAR(*m.min_ttc_s, 1.0, 1e-9);
  EXPECT_NEAR(m.time_below_ttc_s, 0.4, 1e-9);  // 4 steps below 1.5 s
  EXPECT_EQ(m.ttc_conflicts, 2U);
  EXPECT_FALSE(compute_ego_metrics(series({10, 10}, {5, 5}), std::nullopt).min_ttc_s.has_value());  // speed unknown
}

TEST(EgoMetrics, ComfortIsJudgedOverHalfASecond) {
  // One 0.1 s jolt of -0.6 m/s (-6 m/s^2 over a step) is -1.2 m/s^2 over 0.5 s: hard braking, but comfortable as
  // acceleration; a steady -5 m/s^2 for 1 s is not.
  std::vector<double> jolt(30, 10.0);
  for (std::size_t k = 15; k < 30; ++k) jolt[k] = 9.4;
  const EgoMetrics j = compute_ego_metrics(series(jolt), std::nullopt);
  EXPECT_EQ(j.hard_braking_events, 1U);
  EXPECT_DOUBLE_EQ(j.max_accel_mps2, 0.0);
  EXPECT_NEAR(j.max_abs_jerk_mps3, 2.4, 1e-9);  // -1.2 m/s^2 reached and left again within 0.5 s
  EXPECT_DOUBLE_EQ(j.time_uncomfortable_s, 0.0);

  std::vector<double> stop(40, 10.0);
  for (std::size_t k = 10; k < 40; ++k) stop[k] = std::max(5.0, 10.0 - 0.5 * static_cast<double>(k - 9));
  const EgoMetrics b = compute_ego_metrics(series(stop), std::nullopt);
  EXPECT_GT(b.time_uncomfortable_s, 0.4);  // -5 m/s^2 is beyond the -4.05 bound
  EXPECT_NEAR(b.strongest_deceleration_mps2, 5.0, 1e-9);
}

TEST(EgoMetrics, ACollisionLastingSeveralStepsIsOne) {
  std::vector<EgoSample> s = series(std::vector<double>(8, 5.0));
  for (const std::size_t k : {2U, 3U, 4U, 6U}) s[k].colliding = true;
  EXPECT_EQ(compute_ego_metrics(s, std::nullopt).collisions, 2U);
}

TEST(EgoMetrics, ARunOfOneSampleHasNoAccelerationToJudge) {
  // An ego seen for one step only (it appeared as the run ended): no step, so no braking, comfort or time below a gap.
  const EgoMetrics m = compute_ego_metrics(series({12.0}, {3.0}), std::nullopt, std::vector<double>{5.0});
  EXPECT_EQ(m.samples, 1U);
  EXPECT_EQ(m.hard_braking_events, 0U);
  EXPECT_EQ(m.max_accel_mps2, 0.0);
  EXPECT_EQ(m.max_abs_jerk_mps3, 0.0);
  EXPECT_EQ(m.time_uncomfortable_s, 0.0);
  EXPECT_EQ(m.time_below_short_gap_s, 0.0);
  ASSERT_TRUE(m.min_time_gap_s.has_value());
  EXPECT_NEAR(*m.min_time_gap_s, 0.25, 1e-12);
}

TEST(EgoMetrics, TimesThatDoNotIncreaseAreAnError) {
  std::vector<EgoSample> s = series({10, 10});
  s[1].t_s = s[0].t_s;
  EXPECT_THROW(compute_ego_metrics(s, std::nullopt), InputError);
  EgoMetricsParams bad;
  bad.moving_speed_mps = 0;
  EXPECT_THROW(compute_ego_metrics(series({1}), std::nullopt, {}, bad), ConfigError);
  EgoMetricsParams no_window;
  no_window.comfort_window_s = 0;
  EXPECT_THROW(compute_ego_metrics(series({1}), std::nullopt, {}, no_window), ConfigError);
}

}  // namespace
}  // namespace actseq::replay
