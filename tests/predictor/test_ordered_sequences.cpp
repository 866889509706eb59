// The ordered-sequence decoder on hand-made probability tables whose top sequences are worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/predictor/ordered_sequences.hpp"

namespace actseq::predictor {
namespace {

using data::Action;

// One row of class probabilities (c, tl, tr, ll, lr).
using Row = std::array<float, 5>;

// 30 steps: `first` for steps before `switch_step`, `second` from it on.
std::vector<float> table(const Row& first, const Row& second = {}, std::size_t switch_step = 30,
                         std::size_t steps = 30) {
  std::vector<float> out;
  for (std::size_t t = 0; t < steps; ++t)
    for (float v : t < switch_step ? first : second) out.push_back(v);
  return out;
}

std::vector<std::string> codes(const std::vector<ScoredSequence>& sequences) {
  std::vector<std::string> out;
  for (const ScoredSequence& s : sequences) out.push_back(data::format_sequence(s.actions));
  return out;
}

TEST(OrderedSequences, CruiseThroughoutThenTiesInClassOrder) {
  // c 0.9 on every step: c scores 0.9; every other single 0.025, above the pairs (0.9 x 0.025 = 0.0225);
  // the four equal singles rank tl, tr, ll, lr.
  const auto top = most_likely_sequences(table({0.9f, 0.025f, 0.025f, 0.025f, 0.025f}), 5);
  EXPECT_EQ(codes(top), (std::vector<std::string>{"c", "tl", "tr", "ll", "lr"}));
  EXPECT_NEAR(top[0].score, 0.9, 1e-6);
  EXPECT_NEAR(top[1].score, 0.025, 1e-6);
  EXPECT_FALSE(top[0].second_action_from_step);
}

TEST(OrderedSequences, LaneChangeAfterCruiseIsFoundWithItsSwitchStep) {
  // steps 0-14 c 0.8; steps 15-29 ll 0.7, c 0.2, tl 0.04.
  // (c, ll) switching at 15: 0.8 x 0.7 = 0.56. c alone: its weakest step, 0.2. ll alone: 0.05 (steps 0-14), above
  // tl alone (0.04), (tl, ll) = 0.05 x 0.7 = 0.035 and (c, tl) = 0.8 x 0.04 = 0.032.
  const auto probabilities = table({0.8f, 0.05f, 0.05f, 0.05f, 0.05f}, {0.2f, 0.04f, 0.03f, 0.7f, 0.03f}, 15);
  const auto top = most_likely_sequences(probabilities, 3);
  EXPECT_EQ(codes(top), (std::vector<std::string>{"c,ll", "c", "ll"}));
  EXPECT_NEAR(top[0].score, 0.8 * 0.7, 1e-6);
  EXPECT_EQ(top[0].second_action_from_step, 15u);
  EXPECT_NEAR(top[1].score, 0.2, 1e-6);
  EXPECT_NEAR(top[2].score, 0.05, 1e-6);
}

TEST(OrderedSequences, SingleActionWinsOverItsPairsAndEqualPairsRankInClassOrder) {
  // tl 0.6 and c 0.3 on every step: tl alone 0.6 beats every pair (at most 0.6 x 0.3 = 0.18); c alone 0.3; then
  // (c, tl) and (tl, c), both exactly 0.3 x 0.6, in class order (c before tl).
  const auto top = most_likely_sequences(table({0.3f, 0.6f, 0.04f, 0.03f, 0.03f}), 4);
  EXPECT_EQ(codes(top), (std::vector<std::string>{"tl", "c", "c,tl", "tl,c"}));
  EXPECT_EQ(top[2].score, top[3].score);
  EXPECT_NEAR(top[2].score, 0.18, 1e-6);
}

TEST(OrderedSequences, SwitchAtTheFirstAndTheLastStep) {
  // Only the last step is ll: (c, ll) switches at step 29 and beats c alone (0.05 on that step).
  auto late = table({0.9f, 0.025f, 0.025f, 0.025f, 0.025f}, {0.05f, 0.0f, 0.0f, 0.95f, 0.0f}, 29);
  auto top = most_likely_sequences(late, 1);
  EXPECT_EQ(codes(top), (std::vector<std::string>{"c,ll"}));
  EXPECT_EQ(top[0].second_action_from_step, 29u);
  EXPECT_NEAR(top[0].score, 0.9 * 0.95, 1e-6);
  // Only the first step is tr: (tr, c) switches at step 1.
  auto early = table({0.0f, 0.0f, 1.0f, 0.0f, 0.0f}, {0.9f, 0.1f, 0.0f, 0.0f, 0.0f}, 1);
  top = most_likely_sequences(early, 1);
  EXPECT_EQ(codes(top), (std::vector<std::string>{"tr,c"}));
  EXPECT_EQ(top[0].second_action_from_step, 1u);
  EXPECT_NEAR(top[0].score, 0.9, 1e-6);
}

TEST(OrderedSequences, EqualSwitchScoresTakeTheEarliestSwitch) {
  // c and ll both 0.5 everywhere: every switch of (c, ll) scores 0.25; the first one (step 1) is reported.
  const auto all = most_likely_sequences(table({0.5f, 0.0f, 0.0f, 0.5f, 0.0f}), kOrderedSequenceCandidates);
  ASSERT_EQ(all.size(), kOrderedSequenceCandidates);
  EXPECT_EQ(codes(all)[0], "c");
  EXPECT_EQ(codes(all)[1], "ll");
  EXPECT_EQ(codes(all)[2], "c,ll");
  EXPECT_EQ(all[2].second_action_from_step, 1u);
  // Every candidate appears once: suppression never returns a sequence twice.
  auto names = codes(all);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::unique(names.begin(), names.end()), names.end());
}

TEST(OrderedSequences, OneStepHasOnlySingleActions) {
  const std::vector<float> one = {0.1f, 0.2f, 0.3f, 0.25f, 0.15f};
  EXPECT_EQ(codes(most_likely_sequences(one, 10)), (std::vector<std::string>{"tr", "ll", "tl", "lr", "c"}));
}

// 30 steps in three blocks: `first` before `second_from`, `second` before `third_from`, then `third`.
std::vector<float> three_blocks(const Row& first, const Row& second, const Row& third, std::size_t second_from,
                                std::size_t third_from) {
  std::vector<float> out;
  for (std::size_t t = 0; t < 30; ++t)
    for (float v : t < second_from ? first : t < third_from ? second : third) out.push_back(v);
  return out;
}

TEST(OrderedSequences, ThreeActionDecoderFindsCruiseTurnCruiseThatThePaperDecoderCannot) {
  // c 0.9 on steps 0-9 and 20-29, tr 0.8 on 10-19 (c 0.1 there). Triple (c, tr, c): 0.9 x 0.8 x 0.9 = 0.648,
  // switching at 10 and 20. The best pairs: (c, tr) and (tr, c) need tr (or c) on a whole end block whose weakest
  // step is 0.025 (or 0.1): (c, tr) = 0.9 x 0.025, (tr, c) = 0.025 x 0.9; c alone = 0.1.
  const Row cruise = {0.9f, 0.025f, 0.025f, 0.025f, 0.025f};
  const Row right = {0.1f, 0.05f, 0.8f, 0.025f, 0.025f};
  const auto probabilities = three_blocks(cruise, right, cruise, 10, 20);
  const auto with_triples = most_likely_sequences(probabilities, 3, 3);
  ASSERT_EQ(codes(with_triples)[0], "c,tr,c");
  EXPECT_NEAR(with_triples[0].score, 0.9 * 0.8 * 0.9, 1e-6);
  EXPECT_EQ(with_triples[0].second_action_from_step, 10u);
  EXPECT_EQ(with_triples[0].third_action_from_step, 20u);
  EXPECT_EQ(codes(with_triples)[1], "c");  // 0.1, the next best
  // The paper's decoder proposes no triple: c alone is its best.
  const auto paper = most_likely_sequences(probabilities, kOrderedSequenceCandidatesWithTriples);
  EXPECT_EQ(paper.size(), kOrderedSequenceCandidates);
  EXPECT_EQ(codes(paper)[0], "c");
  for (const ScoredSequence& s : paper) EXPECT_LE(s.actions.size(), 2u);
}

TEST(OrderedSequences, ThreeActionDecoderRanksEveryCandidateOnceAndTiesInClassOrder) {
  // Every step equal: every single scores 0.2, every pair 0.04, every triple 0.008; ties in class order.
  const auto all = most_likely_sequences(table({0.2f, 0.2f, 0.2f, 0.2f, 0.2f}), 1000, 3);
  ASSERT_EQ(all.size(), kOrderedSequenceCandidatesWithTriples);
  EXPECT_EQ(codes(all)[5], "c,tl");
  EXPECT_EQ(codes(all)[25], "c,tl,c");  // a1 may come back as a3
  EXPECT_EQ(codes(all)[26], "c,tl,tr");
  auto names = codes(all);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::unique(names.begin(), names.end()), names.end());
  for (const ScoredSequence& s : all)
    for (std::size_t i = 1; i < s.actions.size(); ++i) EXPECT_NE(s.actions[i], s.actions[i - 1]);
  // Two steps have no room for three blocks.
  const std::vector<float> two(10, 0.2f);
  EXPECT_EQ(most_likely_sequences(two, 1000, 3).size(), kOrderedSequenceCandidates);
}

TEST(OrderedSequences, UnknownMaximumLengthIsAConfigError) {
  EXPECT_THROW(most_likely_sequences(table({0.2f, 0.2f, 0.2f, 0.2f, 0.2f}), 3, 4), ConfigError);
  EXPECT_THROW(most_likely_sequences(table({0.2f, 0.2f, 0.2f, 0.2f, 0.2f}), 3, 0), ConfigError);
}

TEST(OrderedSequences, MalformedTablesAreConfigErrors) {
  EXPECT_THROW(most_likely_sequences(std::vector<float>(7, 0.2f), 3), ConfigError);
  EXPECT_THROW(most_likely_sequences(std::vector<float>{}, 3), ConfigError);
  EXPECT_THROW(most_likely_sequences(table({0.2f, 0.2f, 0.2f, 0.2f, 0.2f}), 0), ConfigError);
  auto with_nan = table({0.2f, 0.2f, 0.2f, 0.2f, 0.2f});
  with_nan[17] = std::numeric_limits<float>::quiet_NaN();
  try {
    most_likely_sequences(with_nan, 3);
    FAIL() << "NaN accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("step 3 class tr is not finite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace actseq::predictor
