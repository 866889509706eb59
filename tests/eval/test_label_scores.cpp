// Scores of labels against a truth. Every fixture is asymmetric (false positives != false negatives, cut-at-start !=
// cut-at-end counts), so precision computed with the truth count, a transposed confusion matrix or swapped anatomy
// counters give a different number and fail.
#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/eval/label_scores.hpp"

namespace actseq::eval {

namespace {

using A = Action;
constexpr A c = A::cruise, tl = A::turn_left, ll = A::change_left, lr = A::change_right;

// Truth ll 10 steps: 6 labelled ll, 4 labelled c (4 false negatives); truth c 90 steps: 2 labelled ll (2 false
// positives); truth tl 5 steps, all right.
ConfusionMatrix lane_change_matrix() {
  ConfusionMatrix m;
  m.add(ll, ll, 6);
  m.add(ll, c, 4);
  m.add(c, ll, 2);
  m.add(c, c, 88);
  m.add(tl, tl, 5);
  return m;
}

}  // namespace

TEST(ConfusionMatrix, RowsAreTruthColumnsArePredictions) {
  const ConfusionMatrix m = lane_change_matrix();
  EXPECT_EQ(m.at(ll, c), 4u);  // truth ll labelled c
  EXPECT_EQ(m.at(c, ll), 2u);  // truth c labelled ll
  EXPECT_EQ(m.truth_count(ll), 10u);
  EXPECT_EQ(m.predicted_count(ll), 8u);
  EXPECT_EQ(m.truth_count(c), 90u);
  EXPECT_EQ(m.predicted_count(c), 92u);
  const auto rows = m.row_normalised();
  EXPECT_DOUBLE_EQ(rows[static_cast<std::size_t>(ll)][static_cast<std::size_t>(ll)], 0.6);
  EXPECT_DOUBLE_EQ(rows[static_cast<std::size_t>(ll)][static_cast<std::size_t>(c)], 0.4);
}

TEST(ConfusionMatrix, PrecisionDividesByPredictedRecallByTruth) {
  const ConfusionMatrix m = lane_change_matrix();
  EXPECT_DOUBLE_EQ(*m.precision(ll), 6.0 / 8.0);
  EXPECT_DOUBLE_EQ(*m.recall(ll), 6.0 / 10.0);
  EXPECT_DOUBLE_EQ(*m.f1(ll), 2 * 0.75 * 0.6 / (0.75 + 0.6));  // 2/3: neither 0.75 nor 0.6
  EXPECT_DOUBLE_EQ(*m.precision(c), 88.0 / 92.0);
  EXPECT_DOUBLE_EQ(*m.recall(c), 88.0 / 90.0);
  EXPECT_DOUBLE_EQ(m.accuracy(), 99.0 / 105.0);
  // Recall is defined for a class never predicted, precision is not.
  ConfusionMatrix missed;
  missed.add(lr, c, 3);
  EXPECT_FALSE(missed.precision(lr));
  EXPECT_DOUBLE_EQ(*missed.recall(lr), 0.0);
  EXPECT_DOUBLE_EQ(*missed.f1(lr), 0.0);
  EXPECT_FALSE(missed.recall(c));
  EXPECT_DOUBLE_EQ(*missed.precision(c), 0.0);
}

TEST(StepScores, RejectedStepsAreErrors) {
  StepScores s;
  s.confusion.add(Action::change_left, Action::change_left, 8);
  s.rejected[static_cast<std::size_t>(Action::change_left)] = 2;
  s.confusion.add(Action::cruise, Action::cruise, 90);
  EXPECT_DOUBLE_EQ(s.accuracy(), 98.0 / 100.0);
  EXPECT_DOUBLE_EQ(*s.precision(Action::change_left), 1.0);
  EXPECT_DOUBLE_EQ(*s.recall(Action::change_left), 0.8);
}

TEST(StepScores, RejectedStepsLowerRecallNotPrecision) {
  StepScores s;
  s.confusion = lane_change_matrix();
  s.rejected[static_cast<std::size_t>(ll)] = 5;  // truth ll is now 15 steps, 6 of them labelled ll
  EXPECT_EQ(s.truth_steps(), 110u);
  EXPECT_DOUBLE_EQ(s.accuracy(), 99.0 / 110.0);
  EXPECT_DOUBLE_EQ(*s.precision(ll), 6.0 / 8.0);
  EXPECT_DOUBLE_EQ(*s.recall(ll), 6.0 / 15.0);
  EXPECT_DOUBLE_EQ(*s.f1(ll), 2 * 0.75 * 0.4 / (0.75 + 0.4));
  // A class only ever rejected: recall 0, precision undefined, F1 0.
  StepScores only_rejected;
  only_rejected.add_rejected(std::vector<A>{lr, lr});
  EXPECT_FALSE(only_rejected.precision(lr));
  EXPECT_DOUBLE_EQ(*only_rejected.recall(lr), 0.0);
  EXPECT_DOUBLE_EQ(*only_rejected.f1(lr), 0.0);
}

TEST(StepScores, AddsUnitsStepByStep) {
  const std::vector<A> truth = {c, c, ll, ll, ll, c};
  const std::vector<std::optional<A>> labels = {c, ll, ll, std::nullopt, c, c};
  StepScores s;
  s.add(truth, labels);
  EXPECT_EQ(s.confusion.at(c, ll), 1u);
  EXPECT_EQ(s.confusion.at(ll, c), 1u);
  EXPECT_EQ(s.confusion.at(ll, ll), 1u);
  EXPECT_EQ(s.rejected[static_cast<std::size_t>(ll)], 1u);
  EXPECT_EQ(s.rejected[static_cast<std::size_t>(c)], 0u);
  s.add_rejected(std::vector<A>{c, tl, tl});
  EXPECT_EQ(s.rejected[static_cast<std::size_t>(tl)], 2u);
  EXPECT_EQ(s.truth_steps(), 9u);
  EXPECT_DOUBLE_EQ(*s.precision(ll), 1.0 / 2.0);
  EXPECT_DOUBLE_EQ(*s.recall(ll), 1.0 / 3.0);

  StepScores merged;
  merged.merge(s);
  merged.merge(s);
  EXPECT_EQ(merged.truth_steps(), 18u);
  EXPECT_EQ(merged.rejected[static_cast<std::size_t>(tl)], 4u);
  EXPECT_THROW(s.add(truth, std::vector<std::optional<A>>(5, c)), ConfigError);
}

TEST(UnitCounts, FractionsOfTruthLabelableUnits) {
  UnitCounts u;
  EXPECT_EQ(u.ordered_exact_fraction(), 0.0);
  EXPECT_EQ(u.rejected_fraction(), 0.0);
  u.candidates = 12;
  u.skipped = 1;
  u.truth_unlabelable = 1;
  u.truth_labelable = 10;
  u.rejected = 1;
  u.ordered_exact = 7;
  u.rejected_reasons["off the map"] = 1;
  UnitCounts total;
  total.merge(u);
  total.merge(u);
  EXPECT_EQ(total.candidates, 24u);
  EXPECT_EQ(total.rejected_reasons.at("off the map"), 2u);
  EXPECT_DOUBLE_EQ(total.ordered_exact_fraction(), 0.7);
  EXPECT_DOUBLE_EQ(total.rejected_fraction(), 0.1);
}

// Step:      0  1  2  3  4  5  6  7  8  9 10 11 12 13 14 15 16 17 18 19
// truth:     ll ll ll c  c  c  c  lr lr lr lr lr c  c  c  c  ll ll ll ll
// labelled:  c  ll ll c  ll lr ll lr lr lr c  c  c  lr c  c  c  c  c  ll
// The first ll is cut at the start (1 step missed), the lr is complete (2 missed), the last ll is cut at the end
// (3 missed); steps 4, 5, 6 and 13 are extra lane-change steps.
TEST(WindowErrorAnatomy, SplitsMissedStepsByCutAndCountsExtras) {
  const std::vector<A> truth = {ll, ll, ll, c, c, c, c, lr, lr, lr, lr, lr, c, c, c, c, ll, ll, ll, ll};
  const std::vector<A> labelled = {c, ll, ll, c, ll, lr, ll, lr, lr, lr, c, c, c, lr, c, c, c, c, c, ll};
  WindowErrorAnatomy a;
  a.add(truth, labelled, false);
  EXPECT_EQ(a.lane_change_steps, 12u);
  EXPECT_EQ(a.missed_in_changes_cut_at_start, 1u);
  EXPECT_EQ(a.missed_in_complete_changes, 2u);
  EXPECT_EQ(a.missed_in_changes_cut_at_end, 3u);
  EXPECT_EQ(a.extra_lane_change_steps, 4u);
  EXPECT_EQ(a.ordered_failures, 1u);
  EXPECT_EQ(a.ordered_failures_with_cut_maneuver, 1u);

  // A window with a complete change only, missed entirely: an ordered failure without a cut maneuver.
  a.add(std::vector<A>{c, c, ll, ll, c, c}, std::vector<A>(6, c), false);
  // A window labelled right: counts its lane-change steps, no failure.
  a.add(std::vector<A>{c, lr, lr}, std::vector<A>{c, lr, lr}, true);
  EXPECT_EQ(a.lane_change_steps, 16u);
  EXPECT_EQ(a.missed_in_complete_changes, 4u);
  EXPECT_EQ(a.missed_in_changes_cut_at_end, 3u);
  EXPECT_EQ(a.ordered_failures, 2u);
  EXPECT_EQ(a.ordered_failures_with_cut_maneuver, 1u);

  WindowErrorAnatomy merged;
  merged.merge(a);
  merged.merge(a);
  EXPECT_EQ(merged.missed_in_changes_cut_at_start, 2u);
  EXPECT_EQ(merged.extra_lane_change_steps, 8u);
  EXPECT_EQ(merged.ordered_failures_with_cut_maneuver, 2u);
  EXPECT_THROW(a.add(truth, std::vector<A>(3, c), true), ConfigError);
}

TEST(WindowErrorAnatomy, ChangeToTheWrongSideIsMissedAndExtra) {
  WindowErrorAnatomy a;
  a.add(std::vector<A>{c, ll, ll, c}, std::vector<A>{c, lr, lr, c}, false);
  EXPECT_EQ(a.lane_change_steps, 2u);
  EXPECT_EQ(a.missed_in_complete_changes, 2u);
  EXPECT_EQ(a.extra_lane_change_steps, 2u);
  EXPECT_EQ(a.ordered_failures_with_cut_maneuver, 0u);
}

TEST(TruthTimeline, RecordedSamplesFindTheirTruthAfterDrops) {
  const std::vector<data::TrackSample> truth_samples = {{0.0, 0, 0}, {0.1, 1, 0}, {0.2, 2, 0}, {0.3, 3, 0}};
  const TruthTimeline timeline("veh7", truth_samples, std::vector<A>{c, ll, ll, c});
  // The recording dropped t=0.1; its timestamps carry float noise below a millisecond.
  const std::vector<data::TrackSample> recorded = {{0.0, 0, 0}, {0.2000001, 2, 0}, {0.3, 3, 0}};
  EXPECT_EQ(timeline.actions_at(recorded), (std::vector<A>{c, ll, c}));
  try {
    (void)timeline.actions_at(std::vector<data::TrackSample>{{0.45, 4, 0}});
    FAIL() << "expected an error for a time without truth";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("veh7"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.45"), std::string::npos) << e.what();
  }
  EXPECT_THROW(TruthTimeline("veh8", truth_samples, std::vector<A>{c}), ConfigError);
}

TEST(BoundaryErrors, MergeAppendsInOrder) {
  BoundaryErrors a{{0.1}, {0.2}, 1, 0};
  const BoundaryErrors b{{-0.3, 0.4}, {}, 2, 3};
  a.merge(b);
  EXPECT_EQ(a.start, (std::vector<double>{0.1, -0.3, 0.4}));
  EXPECT_EQ(a.end, (std::vector<double>{0.2}));
  EXPECT_EQ(a.matched, 3u);
  EXPECT_EQ(a.missed, 3u);
}

}  // namespace actseq::eval
