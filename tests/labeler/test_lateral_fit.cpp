// The lane-change extent fit: finds the start and end of a lateral move and tells a move from keeping a lane.
#include <gtest/gtest.h>

#include <random>

#include "actseq/labeler/lateral_fit.hpp"

namespace actseq::labeler {
namespace {

struct Series {
  std::vector<double> t, d;
};

Series ramp(double start, double end, double width, double noise, unsigned seed, double t0 = 0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  Series s;
  for (int k = 0; k <= 80; ++k) {
    const double t = 0.1 * k;
    s.t.push_back(t0 + t);
    s.d.push_back(width * std::clamp((t - start) / (end - start), 0.0, 1.0) + (noise > 0 ? n(rng) : 0.0));
  }
  return s;
}

LateralFitProblem problem(const Series& s, double width, double t0 = 0) {
  LateralFitProblem p{s.t, s.d, 0.0, 0.0, width};
  p.start_min_s = t0 - 5;
  p.start_max_s = t0 + 8;
  p.end_min_s = t0;
  p.end_max_s = t0 + 13;
  return p;
}

TEST(LateralFit, FindsTheStartAndEndOfANoiseFreeRamp) {
  const Series s = ramp(2.03, 5.41, 3.5, 0, 1);
  const auto fit = fit_lateral_move(problem(s, 3.5), ActionParams{}, 0.3);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->start_s, 2.03, 0.03);
  EXPECT_NEAR(fit->end_s, 5.41, 0.03);
  EXPECT_NEAR(fit->to_m - fit->from_m, 3.5, 0.05);
}

TEST(LateralFit, TimesTheFrontWhenTheCentreLagsByTheYaw) {
  // SUMO's kinematics: the front moves at constant lateral speed from 2.0 s to 5.0 s while the yaw rises linearly
  // to its peak at mid-move and back; the centre, 2.5 m behind, is off by 2.5 m * sin(yaw) (lever 0.25 s at 10 m/s:
  // mean yaw = lateral speed / speed).
  const double width = 3.2, rate = width / 3.0, lever = 0.25;
  Series s = ramp(2.0, 5.0, width, 0, 1);
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    const double tau = (s.t[k] - 2.0) / 3.0;
    if (tau > 0 && tau < 1) s.d[k] -= lever * rate * 2 * (1 - std::abs(2 * tau - 1));
  }
  LateralFitProblem p = problem(s, width);
  p.yaw_lever_s = lever;
  const auto fit = fit_lateral_move(p, ActionParams{}, 0.3);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->start_s, 2.0, 0.03);
  EXPECT_NEAR(fit->end_s, 5.0, 0.03);
  // Without the yaw term the centre's move looks late at the start.
  p.yaw_lever_s = 0;
  EXPECT_GT(fit_lateral_move(p, ActionParams{}, 0.3)->start_s, 2.1);
}

TEST(LateralFit, GivesTheSameAnswerOnArgoverseSizedTimestampsAndCopesWithNoise) {
  const double t0 = 315969629.0;  // Argoverse timestamps: prefix sums must not lose the 0.1 s steps
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const Series small = ramp(2.0, 5.0, -3.2, 0.3, seed), large = ramp(2.0, 5.0, -3.2, 0.3, seed, t0);
    const auto a = fit_lateral_move(problem(small, -3.2), ActionParams{}, 0.3);
    const auto b = fit_lateral_move(problem(large, -3.2, t0), ActionParams{}, 0.3);
    ASSERT_TRUE(a && b);
    EXPECT_NEAR(b->start_s - t0, a->start_s, 1e-6);
    EXPECT_NEAR(b->end_s - t0, a->end_s, 1e-6);
    EXPECT_NEAR(a->start_s, 2.0, 0.35) << "seed " << seed;
    EXPECT_NEAR(a->end_s, 5.0, 0.35) << "seed " << seed;
  }
}

TEST(LateralFit, CosineProfileFitsACosineMove) {
  Series s;
  for (int k = 0; k <= 80; ++k) {
    const double t = 0.1 * k, tau = std::clamp((t - 1.5) / 4.0, 0.0, 1.0);
    s.t.push_back(t);
    s.d.push_back(3.5 * 0.5 * (1 - std::cos(3.14159265358979 * tau)));
  }
  ActionParams cosine;
  cosine.lane_change_profile = LateralProfile::cosine;
  const auto fit = fit_lateral_move(problem(s, 3.5), cosine, 0.3);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->start_s, 1.5, 0.05);
  EXPECT_NEAR(fit->end_s, 5.5, 0.05);
  // The straight ramp puts the ends inside the S-curve's slow tails.
  const auto ramp_fit = fit_lateral_move(problem(s, 3.5), ActionParams{}, 0.3);
  EXPECT_GT(ramp_fit->start_s, 1.7);
  EXPECT_LT(ramp_fit->end_s, 5.3);
}

TEST(LateralFit, AMoveBeatsKeepingTheLaneOnlyWhenThereIsOne) {
  const ActionParams params;
  const Series move = ramp(1.0, 4.0, 3.5, 0.3, 9);
  const Series flat = ramp(100, 101, 3.5, 0.3, 9);  // never moves within the samples
  LateralFitProblem p = problem(move, 3.5);
  EXPECT_GT(keep_lane_cost(move.d, 0.0, params, 0.3) - fit_lateral_move(p, params, 0.3)->cost_nats, 100);
  // Keeping the lane: no (start, end) explains the data much better than a level.
  p = problem(flat, 3.5);
  p.end_max_s = 8;
  const auto fit = fit_lateral_move(p, params, 0.3);
  ASSERT_TRUE(fit);
  EXPECT_LT(keep_lane_cost(flat.d, 0.0, params, 0.3) - fit->cost_nats, params.partial_min_gain_nats);
}

TEST(LateralFit, NoFitWithoutSamplesOrFeasibleBounds) {
  LateralFitProblem p;
  EXPECT_FALSE(fit_lateral_move(p, ActionParams{}, 0.3));
  const Series s = ramp(1, 3, 3.5, 0, 1);
  p = problem(s, 3.5);
  p.start_min_s = 5;
  p.start_max_s = 6;
  p.end_min_s = 30;
  p.end_max_s = 31;  // longer than the maximum duration
  EXPECT_FALSE(fit_lateral_move(p, ActionParams{}, 0.3));
}

}  // namespace
}  // namespace actseq::labeler
