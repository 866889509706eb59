// The spread over vehicles: the weighted AP matches score_steps at unit weights, resampling vehicles (not samples)
// widens the interval when one vehicle holds many samples, and the same seed gives the same interval.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/eval/bootstrap.hpp"
#include "actseq/eval/prediction_metrics.hpp"

namespace actseq::eval {
namespace {

// `samples` x `steps` random probability rows (ties included: values on a 0.05 grid) and random truth.
struct Fixture {
  std::vector<float> probabilities;
  std::vector<Action> truth;
  std::size_t steps = 4;
};

Fixture random_fixture(std::size_t samples, std::uint64_t seed) {
  Fixture f;
  std::mt19937_64 random(seed);
  std::uniform_int_distribution<int> grid(0, 20), action(0, 4);
  for (std::size_t i = 0; i < samples * f.steps; ++i) {
    for (std::size_t c = 0; c < action_count; ++c) f.probabilities.push_back(0.05f * static_cast<float>(grid(random)));
    f.truth.push_back(data::all_actions[static_cast<std::size_t>(action(random))]);
  }
  return f;
}

TEST(Bootstrap, UnitWeightsReproduceScoreStepsExactlyTiesIncluded) {
  const Fixture f = random_fixture(200, 3);
  const ProbabilityRows rows{f.probabilities, f.steps};
  const StepMetrics reference = score_steps(rows, f.truth);
  const WeightedApScorer scorer(rows, f.truth);
  const WeightedAp weighted = scorer.score(std::vector<std::uint32_t>(200, 1));
  for (std::size_t c = 0; c < action_count; ++c) {
    ASSERT_TRUE(reference.classes[c].ap && weighted.ap[c]);
    EXPECT_DOUBLE_EQ(*weighted.ap[c], *reference.classes[c].ap) << c;
  }
  EXPECT_DOUBLE_EQ(*weighted.mean_ap, *reference.mean_ap);
  // Weight 2 on every sample is the same ranking and the same shares: the same AP.
  EXPECT_NEAR(*scorer.score(std::vector<std::uint32_t>(200, 2)).mean_ap, *reference.mean_ap, 1e-12);
}

TEST(Bootstrap, WeightsCountSamplesAsDuplicates) {
  // Sample 0 duplicated three times is scored like a table holding it three times.
  const Fixture f = random_fixture(30, 5);
  std::vector<std::uint32_t> weight(30, 1);
  weight[0] = 3;
  weight[7] = 0;
  Fixture copied;
  copied.steps = f.steps;
  const std::size_t row = f.steps * action_count;
  for (std::size_t i = 0; i < 30; ++i)
    for (std::uint32_t k = 0; k < weight[i]; ++k) {
      copied.probabilities.insert(copied.probabilities.end(), f.probabilities.begin() + static_cast<long>(i * row),
                                  f.probabilities.begin() + static_cast<long>((i + 1) * row));
      copied.truth.insert(copied.truth.end(), f.truth.begin() + static_cast<long>(i * f.steps),
                          f.truth.begin() + static_cast<long>((i + 1) * f.steps));
    }
  // Duplicates are placed after the original here, not beside it: ties among equal scores then differ in order, but
  // a tie group is one operating point, so the AP is the same.
  const StepMetrics reference = score_steps({copied.probabilities, copied.steps}, copied.truth);
  const WeightedAp weighted = WeightedApScorer({f.probabilities, f.steps}, f.truth).score(weight);
  for (std::size_t c = 0; c < action_count; ++c) EXPECT_NEAR(*weighted.ap[c], *reference.classes[c].ap, 1e-12) << c;
}

TEST(Bootstrap, ResamplingVehiclesWidensTheIntervalWhenOneVehicleHoldsHalfTheSamples) {
  // 200 samples: vehicle 0 holds 100 (all top-1 hits), 100 other vehicles one each (all misses). top-1 is 0.5.
  // Resampling vehicles draws vehicle 0 zero to several times: a wide interval. Resampling samples (each its own
  // vehicle) gives a narrow one around 0.5.
  const Fixture f = random_fixture(200, 9);
  std::vector<SequenceOutcomeFlags> outcomes(200);
  std::vector<std::uint32_t> by_vehicle(200), by_sample(200);
  for (std::uint32_t i = 0; i < 200; ++i) {
    outcomes[i] = {true, i < 100, true};
    by_vehicle[i] = i < 100 ? 0 : i - 99;
    by_sample[i] = i;
  }
  const BootstrapOptions options{400, 7, 0.95};
  const BootstrapSpread vehicles =
      bootstrap_by_group({f.probabilities, f.steps}, f.truth, by_vehicle, outcomes, options);
  const BootstrapSpread samples = bootstrap_by_group({f.probabilities, f.steps}, f.truth, by_sample, outcomes, options);
  EXPECT_EQ(vehicles.groups, 101u);
  EXPECT_EQ(samples.groups, 200u);
  ASSERT_TRUE(vehicles.top1 && samples.top1);
  const double wide = vehicles.top1->high - vehicles.top1->low;
  const double narrow = samples.top1->high - samples.top1->low;
  EXPECT_GT(wide, 0.5) << vehicles.top1->low << " " << vehicles.top1->high;
  EXPECT_LT(narrow, 0.2) << samples.top1->low << " " << samples.top1->high;
  EXPECT_LT(samples.top1->low, 0.5);
  EXPECT_GT(samples.top1->high, 0.5);
  // Every sample is a maneuver here: the same interval.
  EXPECT_DOUBLE_EQ(vehicles.maneuver_top1->low, vehicles.top1->low);
  ASSERT_TRUE(vehicles.mean_ap);
  EXPECT_LT(vehicles.mean_ap->low, vehicles.mean_ap->high);
}

TEST(Bootstrap, SameSeedSameIntervalsOtherSeedOtherOnes) {
  const Fixture f = random_fixture(120, 11);
  std::vector<std::uint32_t> vehicle(120);
  for (std::uint32_t i = 0; i < 120; ++i) vehicle[i] = i / 4;
  const std::vector<SequenceOutcomeFlags> outcomes(120, {true, true, false});
  const auto a = bootstrap_by_group({f.probabilities, f.steps}, f.truth, vehicle, outcomes, {50, 1, 0.9});
  const auto b = bootstrap_by_group({f.probabilities, f.steps}, f.truth, vehicle, outcomes, {50, 1, 0.9});
  const auto c = bootstrap_by_group({f.probabilities, f.steps}, f.truth, vehicle, outcomes, {50, 2, 0.9});
  EXPECT_EQ(a.mean_ap->low, b.mean_ap->low);
  EXPECT_EQ(a.mean_ap->high, b.mean_ap->high);
  EXPECT_NE(a.mean_ap->low, c.mean_ap->low);
  EXPECT_FALSE(a.maneuver_top1);  // no sample has a maneuver
  EXPECT_DOUBLE_EQ(a.top1->low, 1.0);
}

TEST(Bootstrap, BadInputsAreConfigErrors) {
  const Fixture f = random_fixture(10, 1);
  const std::vector<SequenceOutcomeFlags> outcomes(10);
  std::vector<std::uint32_t> gap = {0, 0, 1, 1, 3, 3, 3, 3, 3, 3};  // vehicle 2 has no sample
  EXPECT_THROW(bootstrap_by_group({f.probabilities, f.steps}, f.truth, gap, outcomes, {}), ConfigError);
  const std::vector<std::uint32_t> short_ids(9, 0);
  EXPECT_THROW(bootstrap_by_group({f.probabilities, f.steps}, f.truth, short_ids, outcomes, {}), ConfigError);
  const std::vector<std::uint32_t> ids(10, 0);
  EXPECT_THROW(bootstrap_by_group({f.probabilities, f.steps}, f.truth, ids, outcomes, {1, 1, 0.95}), ConfigError);
  EXPECT_THROW(bootstrap_by_group({f.probabilities, f.steps}, f.truth, ids, outcomes, {10, 1, 1.0}), ConfigError);
}

}  // namespace
}  // namespace actseq::eval
