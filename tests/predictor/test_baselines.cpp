// The random and k-NN baselines on tiny datasets whose nearest neighbours are known, and the KD-tree against brute
// force (ties included).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "actseq/core/error.hpp"
#include "actseq/predictor/baselines.hpp"
#include "actseq/test/prediction_samples.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::predictor {
namespace {

using data::Action;
using test::future_with;
using test::straight_target;

constexpr double kNorth = std::numbers::pi / 2;

// Probability of class `a` at `step` in a row of 30 x 5.
float at(std::span<const float> row, std::size_t step, Action a) { return row[step * 5 + static_cast<std::size_t>(a)]; }

TEST(KnnFeature, PastPositionsInTheTargetsFrameWhateverItsHeading) {
  for (const double heading : {0.0, kNorth, 2.5, -2.0}) {
    const auto f = knn_feature(straight_target("s", 0, 1.5, heading, future_with(Action::cruise, 0, 0)));
    ASSERT_EQ(f.size(), 40u);
    EXPECT_NEAR(f[0], -19 * 1.5, 1e-4) << heading;  // step 0: 19 steps behind, straight behind
    EXPECT_NEAR(f[1], 0.0, 1e-4) << heading;
    EXPECT_NEAR(f[38], 0.0, 1e-6);  // t0: the origin
  }
  // A car driving north that came from the east (its right): its past positions have negative y.
  data::Sample s = straight_target("s", 0, 1.0, kNorth, future_with(Action::cruise, 0, 0));
  for (int k = 0; k < 20; ++k)
    s.agents[0].observed[static_cast<std::size_t>(k)]->x_m = 0.1f * static_cast<float>(19 - k);
  EXPECT_NEAR(knn_feature(s)[1], -1.9, 1e-4);
}

// Train: straight cars at 5, 10, 15, 20 m/s (0.5 .. 2 m per step), each with its own future.
std::vector<data::Sample> four_speeds() {
  return {straight_target("train-a", 0, 0.5, 0.3, future_with(Action::cruise, 0, 0)),
          straight_target("train-a", 1, 1.0, 1.1, future_with(Action::turn_left, 10, 20)),
          straight_target("train-b", 2, 1.5, -0.7, future_with(Action::change_left, 0, 30)),
          straight_target("train-b", 3, 2.0, 2.9, future_with(Action::turn_right, 0, 5))};
}

TEST(KnnBaseline, NearestSpeedsDecideThePerStepMean) {
  const test::ScratchDir dir("knn_speeds");
  test::write_prediction_dataset(
      dir.path(), {{"train", four_speeds()},
                   {"test", {straight_target("test-a", 9, 1.1, -2.0, future_with(Action::cruise, 0, 0))}}});
  const data::DatasetReader reader(dir.path());
  // 1.1 m/step: nearest 1.0 (turn left from step 10), then 1.5 (change left throughout), then 0.5.
  const KnnBaseline one = KnnBaseline::fit(reader, "train", {1});
  EXPECT_EQ(one.training_size(), 4u);
  EXPECT_EQ(one.neighbours(knn_feature(reader.get("test", 0))), (std::vector<std::size_t>{1}));
  const KnnBaseline two = KnnBaseline::fit(reader, "train", {2});
  EXPECT_EQ(two.name(), "knn-2");
  const Predictions p = predict_split(two, reader, "test", 2);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p.header.source, "knn-2");
  EXPECT_EQ(p.header.split, "test");
  EXPECT_EQ(p.header.dataset_content_hash, reader.manifest().content_hash);
  EXPECT_FLOAT_EQ(at(p.row(0), 0, Action::cruise), 0.5f);
  EXPECT_FLOAT_EQ(at(p.row(0), 0, Action::change_left), 0.5f);
  EXPECT_FLOAT_EQ(at(p.row(0), 12, Action::turn_left), 0.5f);
  EXPECT_FLOAT_EQ(at(p.row(0), 12, Action::cruise), 0.0f);
  EXPECT_FALSE(probability_problem(p.row(0), 30));
  EXPECT_THROW(KnnBaseline::fit(reader, "train", {5}), ConfigError);  // fewer samples than k
}

TEST(KnnBaseline, EqualDistancesGoToTheLowerTrainingPosition) {
  // One-dimensional features (x, 0): training points 3, 1, 3, 1, 10 around a query at 2: four at distance 1.
  const std::vector<float> features = {3, 0, 1, 0, 3, 0, 1, 0, 10, 0};
  std::vector<Action> labels;
  for (const Action a :
       {Action::turn_left, Action::turn_right, Action::change_left, Action::change_right, Action::cruise})
    labels.insert(labels.end(), 30, a);
  const std::vector<float> query = {2, 0};
  for (std::size_t k = 1; k <= 4; ++k) {
    const KnnBaseline knn(features, 2, labels, 30, {k});
    std::vector<std::size_t> expected(k);
    std::iota(expected.begin(), expected.end(), 0u);
    EXPECT_EQ(knn.neighbours(query), expected) << "k = " << k;
  }
  const KnnBaseline five(features, 2, labels, 30, {5});
  EXPECT_EQ(five.neighbours(query), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
}

TEST(KnnBaseline, KdTreeAgreesWithBruteForceIncludingTies) {
  // Small integer coordinates make many exact ties, the case a tree could resolve by its traversal order.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> coordinate(-2, 2);
  constexpr std::size_t n = 600, dim = 6;
  std::vector<float> features(n * dim);
  for (float& v : features) v = static_cast<float>(coordinate(rng));
  const std::vector<Action> labels(n * 30, Action::cruise);
  for (const std::size_t k : {1u, 9u, 50u}) {
    const KnnBaseline knn(features, dim, labels, 30, {k});
    for (int q = 0; q < 50; ++q) {
      std::vector<float> query(dim);
      for (float& v : query) v = static_cast<float>(coordinate(rng));
      std::vector<std::pair<double, std::size_t>> all;
      for (std::size_t i = 0; i < n; ++i) {
        double d = 0;
        for (std::size_t j = 0; j < dim; ++j) d += std::pow(double(features[i * dim + j]) - query[j], 2);
        all.emplace_back(d, i);
      }
      std::sort(all.begin(), all.end());
      std::vector<std::size_t> expected;
      for (std::size_t i = 0; i < k; ++i) expected.push_back(all[i].second);
      ASSERT_EQ(knn.neighbours(query), expected) << "k = " << k << ", query " << q;
    }
  }
}

TEST(KnnBaseline, PredictionsDoNotDependOnTheThreadCount) {
  const test::ScratchDir dir("knn_threads");
  std::vector<data::Sample> train, test;
  for (int i = 0; i < 40; ++i)
    train.push_back(straight_target("train", i, 0.2 + 0.05 * i, 0.1 * i, future_with(Action::turn_left, i % 30, 7)));
  for (int i = 0; i < 25; ++i)
    test.push_back(straight_target("test", 100 + i, 0.25 + 0.07 * i, -0.2 * i, future_with(Action::cruise, 0, 0)));
  test::write_prediction_dataset(dir.path(), {{"train", train}, {"test", test}});
  const data::DatasetReader reader(dir.path());
  const KnnBaseline knn = KnnBaseline::fit(reader, "train", {9});
  const Predictions one = predict_split(knn, reader, "test", 1);
  const Predictions two = predict_split(knn, reader, "test", 2);
  EXPECT_EQ(one.probabilities, two.probabilities);
  EXPECT_EQ(one.positions, (std::vector<std::uint64_t>{0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12,
                                                       13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24}));
}

TEST(RandomBaseline, PredictsTheTrainingClassSharesEverywhere) {
  const test::ScratchDir dir("random_baseline");
  test::write_prediction_dataset(dir.path(),
                                 {{"train", four_speeds()},
                                  {"test",
                                   {straight_target("test", 8, 1.0, 0.0, future_with(Action::turn_left, 0, 30)),
                                    straight_target("test", 9, 3.0, 1.0, future_with(Action::cruise, 0, 0))}}});
  const data::DatasetReader reader(dir.path());
  const RandomBaseline random = RandomBaseline::fit(reader, "train");
  // 120 training steps: cruise 30 + 10 + 25, tl 20, tr 5, ll 30, lr 0.
  EXPECT_DOUBLE_EQ(random.class_shares()[0], 65.0 / 120);
  EXPECT_DOUBLE_EQ(random.class_shares()[1], 20.0 / 120);
  EXPECT_DOUBLE_EQ(random.class_shares()[4], 0.0);
  const Predictions p = predict_split(random, reader, "test");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.header.source, "random");
  for (std::size_t row = 0; row < 2; ++row)
    for (std::size_t t : {0u, 29u}) EXPECT_FLOAT_EQ(at(p.row(row), t, Action::change_left), 30.0f / 120);
  EXPECT_THROW(RandomBaseline({0.5, 0.6, 0, 0, 0}, 30), ConfigError);
}

}  // namespace
}  // namespace actseq::predictor
