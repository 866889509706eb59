// The labeler end to end on small maps: the actions a user would read off the trajectories, clean and with
// 0.3 m of position noise (each noisy case over several seeds).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "actseq/core/error.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/test/map_builders.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::labeler {
namespace {

using data::Action;
using Seq = std::vector<Action>;
constexpr Action c = Action::cruise, tl = Action::turn_left, tr = Action::turn_right, ll = Action::change_left,
                 lr = Action::change_right;

std::vector<Action> actions_of(const TrackLabels& labels) {
  std::vector<Action> out;
  for (const auto& s : labels.steps) out.push_back(s.action.value());
  return out;
}

std::string lanes_of(const map::LaneGraph& g, const TrackLabels& labels) {
  std::string out;
  for (const auto& s : labels.steps) {
    out += s.lane ? std::string_view(g.lane(*s.lane).external_id) : std::string_view("-");
    out += ' ';
  }
  return out;
}

// Noise levels: 0 (one run) and 0.3 m (seeds 1..5).
struct Noise {
  double sigma_m;
  unsigned seeds;
};
const Noise kNoiseFree{0.0, 1};
const Noise kNoisy{0.3, 5};

data::Track noisy(const data::Track& track, const Noise& noise, unsigned seed) {
  return noise.sigma_m > 0 ? test::with_noise(track, noise.sigma_m, seed) : track;
}

class Scenario : public ::testing::TestWithParam<Noise> {
 protected:
  TrackLabels label(const map::LaneGraph& g, const data::Track& track) const { return label_track(g, track, params); }
  LabelerParams params;
};

INSTANTIATE_TEST_SUITE_P(CleanAndNoisy, Scenario, ::testing::Values(kNoiseFree, kNoisy),
                         [](const auto& info) { return info.param.sigma_m > 0 ? "Noisy" : "Clean"; });

// Steps whose action differs from the truth.
int mismatches(const Seq& got, const Seq& truth) {
  int n = 0;
  for (std::size_t k = 0; k < got.size(); ++k) n += got[k] != truth[k];
  return n;
}

TEST_P(Scenario, CruiseAlongACurvedLane) {
  const auto g = test::curved_road();
  const auto clean = test::drive(g, {{"c0", "bend", "c2"}, 60, 10, 10});
  for (unsigned seed = 1; seed <= GetParam().seeds; ++seed) {
    const auto labels = label(g, noisy(clean, GetParam(), seed));
    ASSERT_TRUE(labels.labelable) << labels.reason_detail;
    EXPECT_EQ(labels.ordered, Seq{c}) << "seed " << seed << ": " << data::format_sequence(actions_of(labels));
    EXPECT_EQ(g.lane(*labels.steps[50].lane).external_id, "bend");
  }
}

// At the 4-way intersection of test::four_way_intersection (box |x|,|y| <= 10 m), from the west.
void check_turn(const Scenario& scenario, const map::LaneGraph& g, const char* turn_lane, const char* exit_lane,
                Action turn, const Noise& noise) {
  const double speed = 7.0, start = 50.0;  // 50 m before the box
  const auto clean = test::drive(g, {{"W_in", turn_lane, exit_lane}, start, speed, 12});
  const double turn_length = g.lane(*g.find(turn_lane)).length_m();
  // Truth as the SUMO recorder times it: the steps whose centre has reached the turn lane, i.e. the front was on it
  // half a length of travel earlier.
  const double half_length = test::DriveSpec{}.half_length_m;
  Seq truth;
  for (const auto& s : clean.samples) {
    const double along = start + speed * (s.t_s - clean.samples.front().t_s) - half_length;
    truth.push_back(along > 100.0 && along <= 100.0 + turn_length ? turn : c);
  }
  for (unsigned seed = 1; seed <= noise.seeds; ++seed) {
    const auto labels = label_track(g, noisy(clean, noise, seed), LabelerParams{});
    ASSERT_TRUE(labels.labelable) << labels.reason_detail;
    EXPECT_EQ(labels.ordered, (Seq{c, turn, c})) << "seed " << seed << ": " << lanes_of(g, labels);
    const Seq got = actions_of(labels);
    EXPECT_LE(std::abs(test::first_step(got, turn) - test::first_step(truth, turn)), 2) << "seed " << seed;
    EXPECT_LE(std::abs(test::last_step(got, turn) - test::last_step(truth, turn)), 2) << "seed " << seed;
  }
  (void)scenario;
}

TEST_P(Scenario, LeftTurnAtTheIntersection) {
  check_turn(*this, test::four_way_intersection(false, 0.4), "W>N", "N_out", tl, GetParam());
}

TEST_P(Scenario, RightTurnAtTheIntersection) {
  check_turn(*this, test::four_way_intersection(false, 0.4), "W>S", "S_out", tr, GetParam());
}

TEST_P(Scenario, StraightThroughTheIntersectionIsCruise) {
  const auto g = test::four_way_intersection(false, 0.4);
  const auto clean = test::drive(g, {{"W_in", "W>E", "E_out"}, 50, 9, 10});
  for (unsigned seed = 1; seed <= GetParam().seeds; ++seed) {
    const auto labels = label(g, noisy(clean, GetParam(), seed));
    ASSERT_TRUE(labels.labelable) << labels.reason_detail;
    EXPECT_EQ(labels.ordered, Seq{c}) << "seed " << seed << ": " << lanes_of(g, labels);
  }
}

// Lane changes on the rotated corridor of test::three_lane_corridor: a SUMO-like move at constant lateral
// speed, known start and end; the labelled extent must match within 0.3 s (3 steps).
struct LaneChangeCase {
  std::vector<std::string> lanes;
  double start_s_m;
  double t0_s, duration_s, width_m;
  Action change;
};

void check_lane_change(const map::LaneGraph& g, const LaneChangeCase& lc, const Noise& noise,
                       const LabelerParams& params, double drive_s = 8, double gap_from = -1, double gap_to = -1,
                       test::LateralMotion motion = {}, std::optional<Seq> expected = std::nullopt) {
  test::DriveSpec spec{lc.lanes, lc.start_s_m, 10, drive_s};
  spec.lateral = motion.offset_m ? motion : test::ramp_lane_change(lc.t0_s, lc.duration_s, lc.width_m);
  auto clean = test::drive(g, spec);
  if (gap_from >= 0) clean = test::with_gap(clean, spec.t0_s + gap_from, spec.t0_s + gap_to);
  const Seq truth = test::truth_with_lane_change(clean, lc.t0_s, lc.duration_s, lc.change);
  std::vector<int> boundary_errors;
  for (unsigned seed = 1; seed <= noise.seeds; ++seed) {
    const auto labels = label_track(g, noisy(clean, noise, seed), params);
    ASSERT_TRUE(labels.labelable) << labels.reason_detail;
    const Seq got = actions_of(labels);
    EXPECT_EQ(labels.ordered, expected.value_or(Seq{c, lc.change, c}))
        << "seed " << seed << ": " << data::format_sequence(got) << "\n"
        << lanes_of(g, labels);
    boundary_errors.push_back(std::abs(test::first_step(got, lc.change) - test::first_step(truth, lc.change)));
    boundary_errors.push_back(std::abs(test::last_step(got, lc.change) - test::last_step(truth, lc.change)));
    EXPECT_LE(mismatches(got, truth), 8) << "seed " << seed << ": " << data::format_sequence(got);
  }
  std::sort(boundary_errors.begin(), boundary_errors.end());
  EXPECT_LE(boundary_errors[boundary_errors.size() / 2], 3) << "median boundary error over 0.3 s";
  EXPECT_LE(boundary_errors.back(), 6) << "worst boundary error over 0.6 s";
}

TEST_P(Scenario, LeftLaneChangeWithKnownStartAndEnd) {
  check_lane_change(test::three_lane_corridor(0.4), {{"a0", "b0"}, 10, 2.0, 3.0, 3.5, ll}, GetParam(), params);
}

TEST_P(Scenario, RightLaneChangeWithKnownStartAndEnd) {
  check_lane_change(test::three_lane_corridor(0.4), {{"a2", "b2"}, 10, 2.5, 4.0, -3.5, lr}, GetParam(), params);
}

TEST_P(Scenario, LaneChangeStraightIntoTheNeighbourOfTheSuccessor) {
  // The move crosses the lane line right at the joint x = 100: from a0 into b1.
  check_lane_change(test::three_lane_corridor(0.4), {{"a0", "b0"}, 60, 2.5, 3.0, 3.5, ll}, GetParam(), params);
}

TEST_P(Scenario, LaneChangeAcrossAOneSecondGapInTheSamples) {
  check_lane_change(test::three_lane_corridor(0.4), {{"a0", "b0"}, 10, 2.0, 3.0, 3.5, ll}, GetParam(), params, 8, 3.0,
                    4.0);
}

TEST_P(Scenario, CosineLaneChangeWithTheCosineProfile) {
  LabelerParams cosine = params;
  cosine.actions.lane_change_profile = LateralProfile::cosine;
  check_lane_change(test::three_lane_corridor(0.4), {{"a0", "b0"}, 10, 2.0, 4.0, 3.5, ll}, GetParam(), cosine, 8, -1,
                    -1, test::cosine_lane_change(2.0, 4.0, 3.5));
}

TEST_P(Scenario, LaneChangeThenLeftTurn) {
  // test::two_lane_turn_approach: from the right lane over to the left one (1 s to 4 s), then L1 -> LT (left
  // turn) -> T_out. Driven along the left lanes' chain, starting 3.5 m to its right.
  const auto g = test::two_lane_turn_approach();
  test::DriveSpec spec{{"L0", "L1", "LT", "T_out"}, 3, 9, 13};
  spec.lateral = test::ramp_lane_change(1.0, 3.0, 3.5, -3.5);
  const auto clean = test::drive(g, spec);
  for (unsigned seed = 1; seed <= GetParam().seeds; ++seed) {
    const auto labels = label(g, noisy(clean, GetParam(), seed));
    ASSERT_TRUE(labels.labelable) << labels.reason_detail;
    EXPECT_EQ(labels.ordered, (Seq{c, ll, c, tl, c}))
        << "seed " << seed << ": " << data::format_sequence(actions_of(labels)) << "\n"
        << lanes_of(g, labels);
  }
}

TEST_P(Scenario, UTurnIsNotLabelable) {
  const auto with_uturns = test::four_way_intersection(true, 0.4);
  test::DriveSpec spec{{"W_in", "W>W", "W_out"}, 70, 5, 10};
  spec.half_length_m = 0;  // the builder's u-turn loop is 3.5 m wide: no car fits, so sample the reference point
  const auto clean = test::drive(with_uturns, spec);
  for (unsigned seed = 1; seed <= GetParam().seeds; ++seed) {
    const auto track = noisy(clean, GetParam(), seed);
    const auto labels = label(with_uturns, track);
    EXPECT_FALSE(labels.labelable);
    EXPECT_NE(labels.reason_detail.find("u-turn"), std::string::npos) << labels.reason_detail;
    EXPECT_TRUE(labels.ordered.empty());
    for (const auto& s : labels.steps) EXPECT_FALSE(s.action.has_value());
    // Without u-turn lanes the same drive needs an unconnected transition.
    const auto plain = label(test::four_way_intersection(false, 0.4), track);
    EXPECT_FALSE(plain.labelable);
    EXPECT_NE(plain.reason_detail.find("unconnected"), std::string::npos) << plain.reason_detail;
  }
}

// On the two-way west arm of test::four_way_intersection, a car passes a parked car over the centre line: for 2 s
// its centre is nearer the oncoming lane's centerline than its own. Only the heading term of the emission tells
// the lanes apart (the oncoming lane is within 5 m and the lateral Gaussian prefers it); without it the best path
// jumps onto W_out and back (unconnected: not labelable).
//
//   y=+1.75  W_out <========================================  (westbound, oncoming)
//   y= 0     - - - - - - - - - -.-------------.- - - - - - -  centre line, crossed by 0.95 m
//   y=-1.75  W_in  ===========/  [parked car]  \============>  (eastbound, the car's own lane)
//            x=-110                                      x=-10 (box edge)
TEST_P(Scenario, PassingAParkedCarOverTheCentreLineKeepsTheOwnLane) {
  const auto g = test::four_way_intersection(false, 0.4);
  constexpr double speed = 10.0, swerve_s = 1.5, over_m = 2.7;  // out at 1.5 s, back by 6.0 s
  const auto offset = [=](double t) {
    const double out = std::clamp((t - 1.5) / swerve_s, 0.0, 1.0), back = std::clamp((t - 4.5) / swerve_s, 0.0, 1.0);
    return over_m * (out - back);
  };
  const auto lateral_speed = [=](double t) {
    if (t > 1.5 && t < 1.5 + swerve_s) return over_m / swerve_s;
    if (t > 4.5 && t < 4.5 + swerve_s) return -over_m / swerve_s;
    return 0.0;
  };
  test::DriveSpec spec{{"W_in"}, 10, speed, 7};
  spec.lateral = {offset, [=](double t, double v) { return std::atan2(lateral_speed(t), v); }};
  const auto clean = test::drive(g, spec);
  for (unsigned seed = 1; seed <= GetParam().seeds; ++seed) {
    const auto labels = label(g, noisy(clean, GetParam(), seed));
    ASSERT_TRUE(labels.labelable) << "seed " << seed << ": " << labels.reason_detail;
    EXPECT_EQ(labels.ordered, Seq{c}) << "seed " << seed << ": " << data::format_sequence(actions_of(labels));
    for (const auto& step : labels.steps) EXPECT_EQ(g.lane(*step.lane).external_id, "W_in") << lanes_of(g, labels);
  }
}

TEST_P(Scenario, TrackPartlyOffTheMapIsNotLabelable) {
  const auto g = test::straight_road(0.4);
  test::DriveSpec spec{{"a", "b"}, 10, 10, 6};
  spec.lateral = test::ramp_lane_change(2.0, 2.0, 25.0);  // drives 25 m off the road
  const auto clean = test::drive(g, spec);
  for (unsigned seed = 1; seed <= GetParam().seeds; ++seed) {
    const auto labels = label(g, noisy(clean, GetParam(), seed));
    EXPECT_FALSE(labels.labelable);
    EXPECT_NE(labels.reason_detail.find("off the map"), std::string::npos) << labels.reason_detail;
  }
}

TEST_P(Scenario, TurnAcrossAOneSecondGap) {
  const auto g = test::four_way_intersection(false, 0.4);
  auto clean = test::drive(g, {{"W_in", "W>N", "N_out"}, 50, 7, 12});
  clean = test::with_gap(clean, 1000.0 + 6.0, 1000.0 + 7.0);  // inside the turn
  for (unsigned seed = 1; seed <= GetParam().seeds; ++seed) {
    const auto labels = label(g, noisy(clean, GetParam(), seed));
    ASSERT_TRUE(labels.labelable) << labels.reason_detail;
    EXPECT_EQ(labels.ordered, (Seq{c, tl, c})) << lanes_of(g, labels);
  }
}

// 5 s windows, labelled on their own (as Argoverse forces): a lane change cut by the window.
TEST_P(Scenario, LaneChangeCutByTheEndOfTheWindow) {
  // Starts at 3.3 s, would end at 6.3 s: at 5 s the car is still on its lane (1.7 m of 3.5 m over).
  check_lane_change(test::three_lane_corridor(0.4), {{"a0", "b0"}, 10, 3.3, 3.5, 3.5, ll}, GetParam(), params, 4.9, -1,
                    -1, {}, Seq{c, ll});
}

TEST_P(Scenario, LaneChangeCutByTheStartOfTheWindow) {
  // Started 2 s before the window, ends at 1.5 s: the car is over the line from the first sample.
  const auto g = test::three_lane_corridor(0.4);
  test::DriveSpec spec{{"a0", "b0"}, 10, 10, 4.9};
  spec.lateral = test::ramp_lane_change(-2.0, 3.5, 3.5);
  const auto clean = test::drive(g, spec);
  const Seq truth = test::truth_with_lane_change(clean, -2.0, 3.5, ll);
  std::vector<int> end_errors;
  for (unsigned seed = 1; seed <= GetParam().seeds; ++seed) {
    const auto labels = label(g, noisy(clean, GetParam(), seed));
    ASSERT_TRUE(labels.labelable) << labels.reason_detail;
    const Seq got = actions_of(labels);
    EXPECT_EQ(labels.ordered, (Seq{ll, c})) << "seed " << seed << ": " << data::format_sequence(got);
    end_errors.push_back(std::abs(test::last_step(got, ll) - test::last_step(truth, ll)));
  }
  std::sort(end_errors.begin(), end_errors.end());
  EXPECT_LE(end_errors[end_errors.size() / 2], 3) << "median error of the end over 0.3 s";
  EXPECT_LE(end_errors.back(), 5) << "worst error of the end over 0.5 s";
}

TEST_P(Scenario, NoLaneChangeWhileKeepingTheLaneInAWindow) {
  const auto g = test::three_lane_corridor(0.4);
  const auto clean = test::drive(g, {{"a1", "b1"}, 20, 12, 4.9});
  for (unsigned seed = 1; seed <= 4 * GetParam().seeds; ++seed) {
    const auto labels = label(g, noisy(clean, GetParam(), seed));
    ASSERT_TRUE(labels.labelable) << labels.reason_detail;
    EXPECT_EQ(labels.ordered, Seq{c}) << "seed " << seed << ": " << data::format_sequence(actions_of(labels));
  }
}

TEST_P(Scenario, StationaryVehicleCruisesOnItsLane) {
  const auto g = test::three_lane_corridor(0.4);
  const auto clean = test::drive(g, {{"a1"}, 40, 0.0, 5});
  for (unsigned seed = 1; seed <= GetParam().seeds; ++seed) {
    const auto labels = label(g, noisy(clean, GetParam(), seed));
    ASSERT_TRUE(labels.labelable) << labels.reason_detail;
    EXPECT_EQ(labels.ordered, Seq{c});
    EXPECT_EQ(g.lane(*labels.steps[20].lane).external_id, "a1");
  }
}

TEST(LabelTrack, BadInputGivesAReasonNeverACrash) {
  const auto g = test::straight_road();
  const LabelerParams params;
  data::Track one;
  one.id = "one";
  one.samples = {{0.0, 10, 0}};
  auto labels = label_track(g, one, params);
  EXPECT_FALSE(labels.labelable);
  EXPECT_NE(labels.reason_detail.find("too few samples"), std::string::npos) << labels.reason_detail;

  data::Track short_track = test::drive(g, {{"a"}, 10, 10, 0.5});
  labels = label_track(g, short_track, params);
  EXPECT_FALSE(labels.labelable);
  EXPECT_NE(labels.reason_detail.find("too short"), std::string::npos) << labels.reason_detail;

  data::Track nan_track = test::drive(g, {{"a"}, 10, 10, 3});
  nan_track.samples[5].y_m = std::nan("");
  labels = label_track(g, nan_track, params);
  EXPECT_FALSE(labels.labelable);
  EXPECT_NE(labels.reason_detail.find("non-finite value at sample 5"), std::string::npos) << labels.reason_detail;

  data::Track backwards = test::drive(g, {{"a"}, 10, 10, 3});
  std::swap(backwards.samples[3].t_s, backwards.samples[4].t_s);
  labels = label_track(g, backwards, params);
  EXPECT_FALSE(labels.labelable);
  EXPECT_NE(labels.reason_detail.find("timestamps do not increase"), std::string::npos) << labels.reason_detail;

  data::Track parked_far = test::drive(g, {{"a"}, 10, 0.0, 3});
  for (auto& s : parked_far.samples) s.y_m += 50;
  labels = label_track(g, parked_far, params);
  EXPECT_FALSE(labels.labelable);
  EXPECT_NE(labels.reason_detail.find("off the map"), std::string::npos) << labels.reason_detail;
}

// Every way a track can fail has its own reason, and its detail opens with the category that tables count.
TEST(LabelTrack, EachFailureHasItsTypedReason) {
  const auto g = test::straight_road();
  const LabelerParams params;
  const auto expect_reason = [&](const data::Track& track, NotLabelableReason reason, std::string_view category) {
    const auto labels = label_track(g, track, params);
    EXPECT_FALSE(labels.labelable);
    ASSERT_TRUE(labels.reason.has_value()) << category;
    EXPECT_EQ(*labels.reason, reason) << labels.reason_detail;
    EXPECT_EQ(to_string(reason), category);
    EXPECT_TRUE(labels.reason_detail.starts_with(category)) << labels.reason_detail;
    EXPECT_TRUE(labels.ordered.empty());
  };
  data::Track one;
  one.samples = {{0.0, 10, 0}};
  expect_reason(one, NotLabelableReason::too_few_samples, "too few samples");
  expect_reason(test::drive(g, {{"a"}, 10, 10, 0.5}), NotLabelableReason::too_short, "too short");
  data::Track nan_track = test::drive(g, {{"a"}, 10, 10, 3});
  nan_track.samples[5].x_m = std::numeric_limits<double>::infinity();
  expect_reason(nan_track, NotLabelableReason::non_finite_value, "non-finite value");
  data::Track backwards = test::drive(g, {{"a"}, 10, 10, 3});
  backwards.samples[7].t_s = backwards.samples[6].t_s;
  expect_reason(backwards, NotLabelableReason::timestamps_not_increasing, "timestamps do not increase");
  data::Track far = test::drive(g, {{"a"}, 10, 10, 3});
  for (auto& s : far.samples) s.y_m -= 30;
  expect_reason(far, NotLabelableReason::off_map, "off the map");
  // A 10-year gap was labelled straight through; a 4 s gap (under track.max_gap_s, 5 s) still is, unless the limit
  // is lowered.
  data::Track gap = test::drive(g, {{"a", "b"}, 10, 10, 3});
  for (std::size_t i = 15; i < gap.samples.size(); ++i) gap.samples[i].t_s += 10.0 * 365 * 86400;
  expect_reason(gap, NotLabelableReason::gap_too_long, "gap too long");
  data::Track short_gap = test::drive(g, {{"a", "b"}, 10, 10, 8});
  short_gap.samples.erase(short_gap.samples.begin() + 10, short_gap.samples.begin() + 49);  // t0+0.9 s to t0+4.9 s
  EXPECT_TRUE(label_track(g, short_gap, params).labelable);
  LabelerParams strict = params;
  strict.track.max_gap_s = 3.0;
  EXPECT_EQ(label_track(g, short_gap, strict).reason, NotLabelableReason::gap_too_long);

  const auto with_uturns = test::four_way_intersection(true);
  test::DriveSpec uturn{{"W_in", "W>W", "W_out"}, 70, 5, 10};
  uturn.half_length_m = 0;
  const auto labels = label_track(with_uturns, test::drive(with_uturns, uturn), params);
  EXPECT_EQ(labels.reason, NotLabelableReason::uturn) << labels.reason_detail;
  EXPECT_EQ(to_string(NotLabelableReason::uturn), "u-turn");
  EXPECT_TRUE(labels.reason_detail.starts_with("u-turn: lane W>W")) << labels.reason_detail;

  const auto good = label_track(g, test::drive(g, {{"a", "b"}, 10, 10, 3}), params);
  EXPECT_TRUE(good.labelable);
  EXPECT_FALSE(good.reason.has_value());
  EXPECT_TRUE(good.reason_detail.empty());
}

// The same U-turn on test::four_way_intersection without u-turn lanes: no lane sequence leads from W_in back
// to W_out, so the best path jumps between two lanes with no link (inside the box, W>N to S>W).
//
//   W_out <======== (-10, +1.75)  .
//                                  )  the car turns round inside the box edge
//   W_in  ========> (-10, -1.75)  '
TEST(LabelTrack, AnUnconnectedBestPathIsTypedUnconnected) {
  const auto with_uturns = test::four_way_intersection(true);
  const auto plain = test::four_way_intersection(false);
  test::DriveSpec uturn{{"W_in", "W>W", "W_out"}, 70, 5, 10};
  uturn.half_length_m = 0;
  const auto labels = label_track(plain, test::drive(with_uturns, uturn), LabelerParams{});
  EXPECT_FALSE(labels.labelable);
  ASSERT_TRUE(labels.reason.has_value());
  EXPECT_EQ(*labels.reason, NotLabelableReason::unconnected);
  EXPECT_TRUE(labels.reason_detail.starts_with("unconnected transition from lane W>N to lane S>W"))
      << labels.reason_detail;
  // The lanes stay as a diagnostic: first the approach, last the exit.
  EXPECT_EQ(plain.lane(*labels.steps.front().lane).external_id, "W_in");
  EXPECT_EQ(plain.lane(*labels.steps.back().lane).external_id, "W_out");
}

// An emission model for a detector whose positions lie 3.5 m left of the vehicles: injected into label_track, it
// moves a car driving on the middle lane of test::three_lane_corridor to the right lane.
//
//   y=7.0   a2 ===============> b2 ===============>
//   y=3.5   a1 ===============> b1 ===============>   <- the samples
//   y=0.0   a0 ===============> b0 ===============>   <- where this detector says the car is
class LeftShiftedDetectorEmission final : public EmissionModel {
 public:
  double log_probability(const geometry::Projection& on_lane, const KinematicState&) const override {
    const double d = on_lane.d_m - 3.5;
    return -0.5 * d * d;
  }
};

TEST(LabelTrack, AnInjectedEmissionModelDecidesTheLanes) {
  const auto g = test::three_lane_corridor();
  const auto track = test::drive(g, {{"a1", "b1"}, 60, 10, 8});
  const LabelerParams params;
  const auto lane_ids = [&](const TrackLabels& labels) {
    std::set<std::string> out;
    for (const auto& s : labels.steps) out.insert(g.lane(*s.lane).external_id);
    return out;
  };
  const auto paper = label_track(g, track, params);
  ASSERT_TRUE(paper.labelable) << paper.reason_detail;
  EXPECT_EQ(lane_ids(paper), (std::set<std::string>{"a1", "b1"}));
  const auto shifted = label_track(g, track, params, LeftShiftedDetectorEmission{}, GraphTransitionModel(params.lanes));
  ASSERT_TRUE(shifted.labelable) << shifted.reason_detail;
  EXPECT_EQ(lane_ids(shifted), (std::set<std::string>{"a0", "b0"}));
  EXPECT_EQ(shifted.ordered, Seq{c});
}

TEST(LabelScene, LabelsAllOrTheFocalTrackInSceneOrderForAnyThreadCount) {
  const auto g = test::three_lane_corridor(0.4);
  const auto name = [](std::size_t i) {
    std::string id = "t";
    id += std::to_string(i);  // (not "t" + ...: GCC 12 warns falsely about it)
    return id;
  };
  data::Scene scene;
  scene.source = "scene.csv";
  for (int i = 0; i < 24; ++i) {
    test::DriveSpec spec{{i % 3 == 0 ? "a0" : "a1", i % 3 == 0 ? "b0" : "b1"}, 5.0 + i, 10, 5};
    if (i % 3 == 0) spec.lateral = test::ramp_lane_change(1.0, 3.0, 3.5);
    auto track = test::with_noise(test::drive(g, spec), 0.3, 100 + i);
    track.id = name(static_cast<std::size_t>(i));
    track.type = i == 5 ? data::ObjectType::agent : data::ObjectType::others;
    scene.tracks.push_back(std::move(track));
  }
  data::Track blip;  // shorter than 1 s: not selected by --agents all
  blip.id = "blip";
  blip.samples = {{1000.0, 5, 0}, {1000.1, 6, 0}};
  scene.tracks.push_back(blip);

  const auto one = label_scene(g, scene, LabelerParams{}, AgentSelection::all, 1);
  const auto two = label_scene(g, scene, LabelerParams{}, AgentSelection::all, 2);
  ASSERT_EQ(one.size(), 24u);
  ASSERT_EQ(two.size(), 24u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].track_id, name(i));
    EXPECT_EQ(one[i].track_id, two[i].track_id);
    EXPECT_EQ(one[i].ordered, two[i].ordered);
    EXPECT_EQ(one[i].ordered, (i % 3 == 0 ? Seq{c, ll, c} : Seq{c})) << one[i].track_id;
  }
  const auto focal = label_scene(g, scene, LabelerParams{}, AgentSelection::focal, 2);
  ASSERT_EQ(focal.size(), 1u);
  EXPECT_EQ(focal[0].track_id, "t5");
  scene.tracks[5].type = data::ObjectType::others;
  EXPECT_THROW(label_scene(g, scene, LabelerParams{}, AgentSelection::focal), InputError);
}

}  // namespace
}  // namespace actseq::labeler
