// The replay's open-loop companions on hand-built prediction sequences whose lead times, false alarms, toggles and
// flicker are counted by hand in the comments.
#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/replay/open_loop.hpp"

namespace actseq::replay {
namespace {

using data::Action;

// A prediction of `vehicle` at `t_s` giving change-left probability p_ll at every step (cruise the rest).
OnlinePrediction predict_ll(const std::string& vehicle, double t_s, float p_ll) {
  OnlinePrediction p;
  p.vehicle_id = vehicle;
  p.made_at_s = t_s;
  for (auto& row : p.probabilities) {
    row = {};
    row[static_cast<std::size_t>(Action::cruise)] = 1.0F - p_ll;
    row[static_cast<std::size_t>(Action::change_left)] = p_ll;
  }
  return p;
}

// Truth steps 0 .. last (0.1 s each): cruise, except `action` over [from, to).
std::map<long long, Action> truth_with(Action action, long long from, long long to, long long last = 120) {
  std::map<long long, Action> steps;
  for (long long n = 0; n <= last; ++n) steps[n] = n >= from && n < to ? action : Action::cruise;
  return steps;
}

const ClassOpenLoop& class_of(const OpenLoopScores& s, Action a) {
  for (const ClassOpenLoop& c : s.classes)
    if (c.action == a) return c;
  throw std::runtime_error("no such class");
}

// Vehicle "a" changes lanes to the left from 5.0 s to 8.0 s; predicted every 0.5 s from 0 to 5 s with p(ll):
//   t     0.0  0.5  1.0  1.5  2.0   2.5  3.0   3.5  4.0  4.5  5.0
//   p     0.7  0.2  0.2  0.2  0.55  0.7  0.45  0.7  0.7  0.7  0.7
// Only from 2.0 s does a 3 s horizon reach the change (step 20 + 30 = 50), so the alarm at 0.0 s is false.
std::vector<OnlinePrediction> lane_change_series() {
  const std::vector<float> p = {0.7F, 0.2F, 0.2F, 0.2F, 0.55F, 0.7F, 0.45F, 0.7F, 0.7F, 0.7F, 0.7F};
  std::vector<OnlinePrediction> out;
  for (std::size_t i = 0; i < p.size(); ++i) out.push_back(predict_ll("a", 0.5 * static_cast<double>(i), p[i]));
  return out;
}

OpenLoopParams params_with(std::vector<double> thresholds) {
  OpenLoopParams params;
  params.thresholds = std::move(thresholds);
  params.hysteresis = {0.6, 0.4};
  params.period_s = 0.5;
  return params;
}

TEST(OpenLoop, LeadTimeFalseAlarmsAndMissesCountedByHand) {
  const TruthActions truth = {{"a", truth_with(Action::change_left, 50, 80)}};
  const OpenLoopScores s = score_open_loop(lane_change_series(), truth, params_with({0.5, 0.6, 0.8}));
  EXPECT_EQ(s.predictions, 11U);
  EXPECT_EQ(s.runs, 1U);
  EXPECT_DOUBLE_EQ(s.vehicle_s, 5.5);
  const ClassOpenLoop& ll = class_of(s, Action::change_left);
  ASSERT_EQ(ll.sweep.size(), 3U);
  // 0.5: alarms {0.0} false, {2.0, 2.5} and {3.5 .. 5.0} true; the event alarmed first at 2.0 s: 3 s ahead.
  const AlarmScore& half = ll.sweep[0];
  EXPECT_EQ(half.events, 1U);
  EXPECT_EQ(half.detected, 1U);
  EXPECT_EQ(half.missed(), 0U);
  EXPECT_NEAR(*half.median_lead_s, 3.0, 1e-9);
  EXPECT_EQ(half.alarms, 3U);
  EXPECT_EQ(half.false_alarms, 1U);  // one false alarm, no miss
  EXPECT_NEAR(half.false_alarms_per_vehicle_hour, 3600.0 / 5.5, 1e-9);
  EXPECT_NEAR(half.toggles_per_vehicle_s, 4 / 5.5, 1e-9);  // off at 0.5, on at 2.0, off at 3.0, on at 3.5
  // 0.6: the 0.55 at 2.0 s no longer alarms: 2.5 s ahead.
  EXPECT_NEAR(*ll.sweep[1].median_lead_s, 2.5, 1e-9);
  EXPECT_EQ(ll.sweep[1].false_alarms, 1U);
  // 0.8: nothing alarms: the change is missed, no false alarm.
  const AlarmScore& high = ll.sweep[2];
  EXPECT_EQ(high.events, 1U);
  EXPECT_EQ(high.missed(), 1U);
  EXPECT_FALSE(high.median_lead_s);
  EXPECT_EQ(high.false_alarms, 0U);
  // The other classes never alarm and have no event.
  EXPECT_EQ(class_of(s, Action::turn_left).sweep[0].alarms, 0U);
  EXPECT_EQ(class_of(s, Action::change_right).sweep[0].events, 0U);
}

TEST(OpenLoop, HysteresisHalvesTheTogglesAndCostsHalfASecondOfLead) {
  const TruthActions truth = {{"a", truth_with(Action::change_left, 50, 80)}};
  const OpenLoopScores s = score_open_loop(lane_change_series(), truth, params_with({0.5}));
  const ClassOpenLoop& ll = class_of(s, Action::change_left);
  // Plain 0.4: on at 0.0, off 0.5-1.5, on from 2.0 (0.45 >= 0.4): lead 3.0 s, 2 toggles.
  EXPECT_NEAR(*ll.at_off.median_lead_s, 3.0, 1e-9);
  EXPECT_NEAR(ll.at_off.toggles_per_vehicle_s, 2 / 5.5, 1e-9);
  // Plain 0.6: on 0.0, 2.5, 3.5-5.0: 4 toggles.
  EXPECT_NEAR(ll.at_on.toggles_per_vehicle_s, 4 / 5.5, 1e-9);
  // Hysteresis 0.6/0.4: 0.55 at 2.0 s does not turn it on, 0.45 at 3.0 s keeps it on: on 0.0 and 2.5-5.0.
  EXPECT_NEAR(*ll.hysteresis.median_lead_s, 2.5, 1e-9);  // half a second later than plain 0.4
  EXPECT_EQ(ll.hysteresis.alarms, 2U);
  EXPECT_EQ(ll.hysteresis.false_alarms, 1U);
  EXPECT_NEAR(ll.hysteresis.toggles_per_vehicle_s, 2 / 5.5, 1e-9);
  EXPECT_EQ(ll.hysteresis.off, 0.4);
  EXPECT_LT(ll.hysteresis.toggles_per_vehicle_s, ll.at_on.toggles_per_vehicle_s);
}

TEST(OpenLoop, FlickerCountsChangesOfTheMostLikelyAction) {
  // Most likely: ll where p >= 0.55, else cruise: ll c c c ll ll c ll ll ll ll: 4 changes in 5.5 vehicle-s.
  const TruthActions truth = {{"a", truth_with(Action::change_left, 50, 80)}};
  const OpenLoopScores s = score_open_loop(lane_change_series(), truth, params_with({0.5}));
  EXPECT_EQ(s.most_likely_changes, 4U);
  EXPECT_NEAR(s.flicker_per_vehicle_s, 4 / 5.5, 1e-9);
}

TEST(OpenLoop, RunsBreakAtGapsAndVehiclesWithoutTruthAreLeftOut) {
  // "b" cruises; predicted with p(ll) 0.7 at 0 s and 2 s (a gap of 4 periods: two runs) and 0.2 at 2.5 s.
  // "ghost" has no truth. "late" changes lanes at 5 s but is first predicted at 5 s: no event.
  const TruthActions truth = {{"b", truth_with(Action::cruise, 0, 0)},
                              {"late", truth_with(Action::change_left, 50, 80)}};
  const std::vector<OnlinePrediction> predictions = {predict_ll("b", 0.0, 0.7F), predict_ll("ghost", 0.0, 0.7F),
                                                     predict_ll("b", 2.0, 0.7F), predict_ll("b", 2.5, 0.2F),
                                                     predict_ll("late", 5.0, 0.7F)};
  const OpenLoopScores s = score_open_loop(predictions, truth, params_with({0.5}));
  EXPECT_EQ(s.predictions, 4U);
  EXPECT_EQ(s.runs, 3U);  // b: {0}, {2, 2.5}; late: {5}
  const AlarmScore& ll = class_of(s, Action::change_left).sweep[0];
  EXPECT_EQ(ll.alarms, 3U);                              // b at 0 s, b at 2 s (a new run), late at 5 s
  EXPECT_EQ(ll.false_alarms, 2U);                        // b's two; late's horizon holds its change
  EXPECT_EQ(ll.events, 0U);                              // late's change had no prediction before it
  EXPECT_NEAR(ll.toggles_per_vehicle_s, 1 / 2.0, 1e-9);  // only b's 2 s -> 2.5 s within a run
  EXPECT_EQ(s.most_likely_changes, 1U);
}

TEST(OpenLoop, BadHysteresisIsAConfigErrorNamingTheOption) {
  OpenLoopParams params;
  params.hysteresis = {0.3, 0.5};  // off above on
  try {
    score_open_loop({}, {}, params);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--hysteresis"), std::string::npos) << e.what();
  }
  params.hysteresis = {0.6, 0.4};
  params.thresholds = {0.0};
  EXPECT_THROW(score_open_loop({}, {}, params), ConfigError);
}

}  // namespace
}  // namespace actseq::replay
