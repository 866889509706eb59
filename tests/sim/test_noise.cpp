// Noise model statistics (seeded, so these numbers are fixed): white noise sigma, bias drift, dropped samples.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "actseq/core/error.hpp"
#include "actseq/sim/noise.hpp"

namespace actseq::sim {
namespace {

// `tracks` parked vehicles at the origin, `samples` steps of 0.1 s each.
data::Scene parked(std::size_t tracks, std::size_t samples) {
  data::Scene scene;
  scene.city = "test";
  for (std::size_t i = 0; i < tracks; ++i) {
    data::Track track;
    track.id = fmt::format("v{}", i);
    for (std::size_t k = 0; k < samples; ++k) track.samples.push_back({0.1 * static_cast<double>(k), 0.0, 0.0});
    scene.tracks.push_back(track);
  }
  return scene;
}

struct Moments {
  double mean = 0;
  double sd = 0;
};
Moments moments(const std::vector<double>& v) {
  Moments m;
  for (const double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (const double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = std::sqrt(m.sd / static_cast<double>(v.size() - 1));
  return m;
}

TEST(NoiseModel, WhiteNoiseHasTheRequestedSigmaAndNoMean) {
  NoiseParams params;
  params.position_sigma_m = 0.3;
  params.bias_sigma_m = 0;
  params.drop_probability = 0;
  const data::Scene noisy = apply_noise(parked(4, 5000), params, 42);
  std::vector<double> xs;
  std::vector<double> ys;
  for (const auto& track : noisy.tracks)
    for (const auto& s : track.samples) {
      xs.push_back(s.x_m);
      ys.push_back(s.y_m);
    }
  ASSERT_EQ(xs.size(), 20000u);
  EXPECT_NEAR(moments(xs).mean, 0.0, 0.01);
  EXPECT_NEAR(moments(ys).mean, 0.0, 0.01);
  EXPECT_NEAR(moments(xs).sd, 0.3, 0.01);
  EXPECT_NEAR(moments(ys).sd, 0.3, 0.01);
}

TEST(NoiseModel, BiasDriftsSlowlyAroundItsStationarySigma) {
  NoiseParams params;
  params.position_sigma_m = 0;
  params.bias_sigma_m = 0.5;
  params.bias_time_constant_s = 10;
  params.drop_probability = 0;
  const data::Scene noisy = apply_noise(parked(2000, 20), params, 7);
  // Across tracks: the bias is distributed with the stationary sigma.
  std::vector<double> first;
  // Within a track: consecutive steps are nearly equal, exp(-0.1 s / 10 s) correlated.
  double step_variance = 0;
  std::size_t steps = 0;
  for (const auto& track : noisy.tracks) {
    first.push_back(track.samples.front().x_m);
    for (std::size_t k = 1; k < track.samples.size(); ++k, ++steps)
      step_variance += std::pow(track.samples[k].x_m - track.samples[k - 1].x_m, 2);
  }
  EXPECT_NEAR(moments(first).sd, 0.5, 0.025);
  EXPECT_NEAR(moments(first).mean, 0.0, 0.03);
  // Var(b_k+1 - b_k) = 2 sigma^2 (1 - exp(-dt/tau)) = 2 * 0.25 * 0.00995 -> sd 0.0705 m per step.
  EXPECT_NEAR(std::sqrt(step_variance / static_cast<double>(steps)), 0.0705, 0.004);
}

TEST(NoiseModel, DropsTheRequestedFractionAndNeverTouchesTheTruth) {
  NoiseParams params;
  params.drop_probability = 0.1;
  const data::Scene truth = parked(10, 2000);
  NoiseReport report;
  const data::Scene noisy = apply_noise(truth, params, 3, &report);
  EXPECT_EQ(report.samples_in, 20000u);
  EXPECT_NEAR(static_cast<double>(report.samples_dropped) / 20000.0, 0.1, 0.007);
  std::size_t kept = 0;
  for (const auto& track : noisy.tracks) kept += track.samples.size();
  EXPECT_EQ(kept, report.samples_in - report.samples_dropped);
  for (const auto& track : truth.tracks)
    for (const auto& s : track.samples) ASSERT_EQ(s.x_m, 0.0);
}

TEST(NoiseModel, SameSeedSameNoiseAndEachTrackIndependentOfTheOthers) {
  const NoiseParams params;
  const data::Scene two = parked(2, 50);
  const data::Scene one = parked(1, 50);
  const data::Scene a = apply_noise(two, params, 11);
  const data::Scene b = apply_noise(two, params, 11);
  const data::Scene c = apply_noise(two, params, 12);
  const data::Scene alone = apply_noise(one, params, 11);
  ASSERT_EQ(a.tracks[0].samples.size(), b.tracks[0].samples.size());
  EXPECT_EQ(a.tracks[0].samples[3].x_m, b.tracks[0].samples[3].x_m);
  EXPECT_NE(a.tracks[0].samples[3].x_m, c.tracks[0].samples[3].x_m);
  EXPECT_EQ(a.tracks[0].samples[3].x_m, alone.tracks[0].samples[3].x_m);  // v1's presence changes nothing for v0
  EXPECT_NE(a.tracks[0].samples[3].x_m, a.tracks[1].samples[3].x_m);
}

TEST(NoiseModel, AllZeroIsAnExactCopyAndBadParametersAreRejected) {
  NoiseParams off{0, 0, 10, 0};
  const data::Scene truth = parked(1, 5);
  const data::Scene copy = apply_noise(truth, off, 1);
  ASSERT_EQ(copy.tracks[0].samples.size(), 5u);
  EXPECT_EQ(copy.tracks[0].samples[4].x_m, 0.0);
  EXPECT_THROW(apply_noise(truth, NoiseParams{-0.1, 0, 10, 0}, 1), ConfigError);
  EXPECT_THROW(apply_noise(truth, NoiseParams{0.3, 0, 0, 0}, 1), ConfigError);
  EXPECT_THROW(apply_noise(truth, NoiseParams{0.3, 0, 10, 1.0}, 1), ConfigError);
}

TEST(NoiseModel, TrackWithEverySampleDroppedIsLeftOutAndCounted) {
  NoiseParams params;
  params.drop_probability = 0.9;
  NoiseReport report;
  const data::Scene noisy = apply_noise(parked(400, 1), params, 5, &report);
  EXPECT_GT(report.tracks_lost, 300u);
  EXPECT_EQ(noisy.tracks.size(), 400u - report.tracks_lost);
}

}  // namespace
}  // namespace actseq::sim
