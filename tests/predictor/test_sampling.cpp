// The paper's weighted random sampling: frequencies follow the weights, zero weights are never drawn, and the order
// is fixed for a seed (a golden list, so a change of engine or search shows up).
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/predictor/sampling.hpp"

namespace actseq::predictor {
namespace {

TEST(WeightedSampling, FrequenciesFollowTheWeights) {
  const std::vector<double> weights = {1.0, 3.0, 0.0, 6.0};  // shares 0.1, 0.3, 0, 0.6
  const std::size_t count = 200000;
  const std::vector<std::size_t> order = weighted_sample_order(weights, count, 7);
  ASSERT_EQ(order.size(), count);
  std::vector<double> share(weights.size(), 0.0);
  for (const std::size_t position : order) share.at(position) += 1.0 / count;
  EXPECT_NEAR(share[0], 0.1, 0.005);
  EXPECT_NEAR(share[1], 0.3, 0.005);
  EXPECT_EQ(share[2], 0.0);
  EXPECT_NEAR(share[3], 0.6, 0.005);
}

TEST(WeightedSampling, TheOrderIsFixedForASeed) {
  const std::vector<double> weights = {1.0, 3.0, 10.0, 1.0, 1.0};  // plain, turn, lane change, plain, plain
  // Computed by an independent Python implementation of mt19937_64 and the same cumulative search.
  const std::vector<std::size_t> golden = {2, 2, 2, 1, 3, 1, 2, 2, 2, 2, 0, 2, 2, 2, 2, 4, 2, 2, 0, 1};
  EXPECT_EQ(weighted_sample_order(weights, golden.size(), 42), golden);
  EXPECT_EQ(weighted_sample_order(weights, 50, 42), weighted_sample_order(weights, 50, 42));
  EXPECT_NE(weighted_sample_order(weights, 50, 42), weighted_sample_order(weights, 50, 43));
}

TEST(WeightedSampling, ASinglePositiveWeightIsAlwaysDrawn) {
  const std::vector<double> weights = {0.0, 0.0, 2.5, 0.0};
  EXPECT_EQ(weighted_sample_order(weights, 5, 1), (std::vector<std::size_t>(5, 2)));
}

TEST(WeightedSampling, BadWeightsAreConfigErrors) {
  const std::vector<double> negative = {1.0, -1.0};
  EXPECT_THROW(weighted_sample_order(negative, 3, 1), ConfigError);
  const std::vector<double> not_finite = {1.0, std::numeric_limits<double>::infinity()};
  EXPECT_THROW(weighted_sample_order(not_finite, 3, 1), ConfigError);
  const std::vector<double> zeros = {0.0, 0.0};
  EXPECT_THROW(weighted_sample_order(zeros, 3, 1), ConfigError);
  EXPECT_TRUE(weighted_sample_order(zeros, 0, 1).empty());  // nothing asked, nothing to refuse
}

}  // namespace
}  // namespace actseq::predictor
