// The RTS smoother: recovers velocity and acceleration, copes with gaps, and its causal mode never looks ahead.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "actseq/core/error.hpp"
#include "actseq/labeler/smoother.hpp"

namespace actseq::labeler {
namespace {

std::vector<data::TrackSample> constant_velocity(double vx, double vy, int count, double noise_m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m);
  std::vector<data::TrackSample> samples;
  for (int k = 0; k < count; ++k) {
    const double t = 0.1 * k;
    samples.push_back({315969629.0 + t, 2500 + vx * t + (noise_m > 0 ? noise(rng) : 0.0),
                       1200 + vy * t + (noise_m > 0 ? noise(rng) : 0.0)});
  }
  return samples;
}

TEST(Smoother, RecoversTheVelocityOfANoiseFreeConstantVelocityTrack) {
  const auto samples = constant_velocity(8.0, -3.0, 50, 0.0, 1);
  const auto states = smooth_track(samples, SmootherParams{});
  ASSERT_EQ(states.size(), samples.size());
  for (const auto& s : states) {
    EXPECT_NEAR(s.velocity.x(), 8.0, 0.05);
    EXPECT_NEAR(s.velocity.y(), -3.0, 0.05);
    EXPECT_NEAR(s.acceleration.norm(), 0.0, 0.1);
  }
  EXPECT_DOUBLE_EQ(states[7].t_s, samples[7].t_s);
}

TEST(Smoother, AveragesOutPositionNoiseAndStillRecoversTheVelocity) {
  const auto samples = constant_velocity(10.0, 4.0, 50, 0.3, 7);
  const auto states = smooth_track(samples, SmootherParams{});
  double position_error = 0, raw_error = 0;
  for (std::size_t k = 5; k + 5 < states.size(); ++k) {
    const double t = 0.1 * static_cast<double>(k);
    const geometry::Point truth(2500 + 10 * t, 1200 + 4 * t);
    position_error += (states[k].position - truth).squaredNorm();
    raw_error += (geometry::Point(samples[k].x_m, samples[k].y_m) - truth).squaredNorm();
    EXPECT_NEAR(states[k].velocity.x(), 10.0, 0.5) << "step " << k;
    EXPECT_NEAR(states[k].velocity.y(), 4.0, 0.5) << "step " << k;
  }
  EXPECT_LT(position_error, 0.4 * raw_error);  // smoothing removes most of the noise
  EXPECT_LT(states[25].position_sigma_m(), 0.3);
}

TEST(Smoother, RecoversAConstantAcceleration) {
  std::vector<data::TrackSample> samples;
  for (int k = 0; k < 60; ++k) {
    const double t = 0.1 * k;
    samples.push_back({t, 5 * t + 0.5 * 2.0 * t * t, 0.0});
  }
  const auto states = smooth_track(samples, SmootherParams{});
  for (std::size_t k = 10; k + 10 < states.size(); ++k) {  // the ends lean on the acceleration prior
    EXPECT_NEAR(states[k].acceleration.x(), 2.0, 0.1);
    EXPECT_NEAR(states[k].velocity.x(), 5 + 2.0 * 0.1 * static_cast<double>(k), 0.05);
  }
}

TEST(Smoother, HandlesIrregularTimestampsAndAOneSecondGap) {
  std::vector<data::TrackSample> samples;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(0.05, 0.15);
  double t = 0;
  while (t < 6) {
    samples.push_back({t, 12 * t, -2 * t});
    t += (t > 2.5 && t < 2.7) ? 1.0 : jitter(rng);
  }
  const auto states = smooth_track(samples, SmootherParams{});
  for (const auto& s : states) {
    EXPECT_NEAR(s.velocity.x(), 12.0, 0.1);
    EXPECT_NEAR(s.velocity.y(), -2.0, 0.1);
  }
}

TEST(Smoother, CausalModeUsesNoFutureSample) {
  auto samples = constant_velocity(9.0, 1.0, 40, 0.3, 11);
  const auto before = smooth_track(samples, SmootherParams{}, SmoothingMode::causal);
  const auto smoothed_before = smooth_track(samples, SmootherParams{}, SmoothingMode::bidirectional);
  samples[30].x_m += 5.0;  // a large change at step 30
  const auto after = smooth_track(samples, SmootherParams{}, SmoothingMode::causal);
  const auto smoothed_after = smooth_track(samples, SmootherParams{}, SmoothingMode::bidirectional);
  for (std::size_t k = 0; k < 30; ++k) {
    EXPECT_EQ(before[k].position, after[k].position) << "causal state " << k << " saw a future sample";
    EXPECT_EQ(before[k].velocity, after[k].velocity);
  }
  EXPECT_NE(before[30].position, after[30].position);
  // The bidirectional smoother does look ahead, so the test above can fail.
  EXPECT_NE(smoothed_before[29].position, smoothed_after[29].position);
}

TEST(Smoother, RejectsNonFiniteAndNonIncreasingSamplesWithTheSampleIndex) {
  std::vector<data::TrackSample> samples = {{0.0, 0, 0}, {0.1, std::nan(""), 0}, {0.2, 2, 0}};
  try {
    (void)smooth_track(samples, SmootherParams{});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sample 1"), std::string::npos) << e.what();
  }
  samples[1].x_m = 1;
  samples[2].t_s = 0.1;
  EXPECT_THROW((void)smooth_track(samples, SmootherParams{}), InputError);
  EXPECT_TRUE(smooth_track(std::vector<data::TrackSample>{}, SmootherParams{}).empty());
  const auto one = smooth_track(std::vector<data::TrackSample>{{5.0, 1, 2}}, SmootherParams{});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].position, geometry::Point(1, 2));
}

}  // namespace
}  // namespace actseq::labeler
