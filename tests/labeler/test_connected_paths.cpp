// Labeler failure class 2 of issue 9: a track whose best lane path needs the paper's alpha (an unconnected
// transition) is labelled on the best fully connected path when that one stays within the bounds
// (lanes.connected_max_outside_m / _s, never against its lanes): corner cuts, late tight turns and drifts across a
// fork. U-turns,
// wrong-way driving and real jumps between roads with no link stay not labelable. Fixtures: hand-made Argoverse 2 log
// maps and one Argoverse CSV per track (tests/fixtures/labeler_connected_paths/make_fixtures.py).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/map/readers.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::labeler {
namespace {

const std::filesystem::path kFolder = std::filesystem::path(TEST_DATA_DIR) / "labeler_connected_paths";

// The four maps of the fixtures (lane ids as in the JSON; drawings in make_fixtures.py):
//
// "junction": a 4-way intersection, one lane per direction, box |x|, |y| <= 12 m, no u-turn lanes.
//
//                    N_in 104 | N_out 204
//                        v    ^
//   W_out 201 <----  +--------------+  <---- E_in 102       from S_in: 304 straight (x = +1.75),
//                    |  301..312    |                                  305 left onto W_out (radius 13.75 m),
//   W_in 101  ---->  +--------------+  ----> E_out 202                 306 right onto E_out (radius 10.25 m)
//                        v    ^                             from E_in: 307 straight (y = +1.75) onto W_out
//                   S_out 203 | S_in 103                    from W_in: 301 straight (y = -1.75) onto E_out
//
// "roads": a fork, P 11 -> {A 12 straight, B 14 bending 3.5 m to the right over 30 m} -> A2 13 / B2 15 (A and B
// overlap where they begin and are not neighbours); and pairs of parallel roads with no link between them, 6 m
// (G 21/22 and H 23/24), 4.5 m (K 31/32 and M 33/34) and 3.5 m apart (Q 51/52 and R 53/54).
//
//   y=0      P 11 =========> A 12 ============================> A2 13
//   y=-3.5   x=0        x=60  \____ B 14 (x 60..120) =========> B2 15
//
// "dualturn": a dual left turn, approach lanes L0 71 and L1 72 (its left neighbour) turning on concentric arcs onto
// X1 75 and X2 76 (neighbours): T0 73 (outer, radius 17.25 m) and T1 74 (inner, 13.75 m), no neighbours.
//
//              X2 76 ^  ^ X1 75
//                    |  |
//           T1 74  _/ _/  T0 73
//   L1 72 ======> _/ _/
//   L0 71 ======>___/
//
// "oneway": a one-way street, O1 41 (x 120 -> 60) -> O2 42 (x 60 -> 0), westbound along y = 0.
std::filesystem::path map_file(const char* name) {
  std::filesystem::path path = kFolder / "log_map_archive_connected-";
  path += name;
  path += "____TST_city_4.json";
  return path;
}

std::filesystem::path track_file(const char* name) {
  std::filesystem::path path = kFolder / name;
  path += ".csv";  // (not std::string + ".csv": GCC 12 warns falsely about it)
  return path;
}

class ConnectedPaths : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    maps_ = new std::map<std::string, map::LaneGraph>();
    for (const char* name : {"junction", "roads", "dualturn", "oneway"})
      maps_->emplace(name, map::read_argoverse2_json(map_file(name)));
  }
  static void TearDownTestSuite() { delete maps_; }

  static const map::LaneGraph& graph(const char* map_name) { return maps_->at(map_name); }

  // The fixture track, clean (seed 0) or with 0.2 m of noise on each coordinate.
  static TrackLabels label(const char* map_name, const char* track, unsigned seed = 0,
                           const LabelerParams& params = {}) {
    const data::Track clean = data::read_argoverse_csv(track_file(track)).tracks.at(0);
    return label_track(graph(map_name), seed == 0 ? clean : test::with_noise(clean, 0.2, seed), params);
  }

  // The lanes the track is labelled on, each once, in order (external ids).
  static std::vector<std::string> lane_sequence(const char* map_name, const TrackLabels& labels) {
    std::vector<std::string> ids;
    for (const LabeledStep& step : labels.steps)
      if (step.lane && (ids.empty() || ids.back() != graph(map_name).lane(*step.lane).external_id))
        ids.push_back(graph(map_name).lane(*step.lane).external_id);
    return ids;
  }

  // The lanes of the steps with action `a` (external ids, each once).
  static std::vector<std::string> lanes_with(const char* map_name, const TrackLabels& labels, data::Action a) {
    std::vector<std::string> ids;
    for (const LabeledStep& step : labels.steps)
      if (step.action == a && step.lane && (ids.empty() || ids.back() != graph(map_name).lane(*step.lane).external_id))
        ids.push_back(graph(map_name).lane(*step.lane).external_id);
    return ids;
  }

  static std::map<std::string, map::LaneGraph>* maps_;
};
std::map<std::string, map::LaneGraph>* ConnectedPaths::maps_ = nullptr;

using Ids = std::vector<std::string>;

// (a) On the outer lane of the dual left turn, cutting the corner: pulled up to 2.5 m towards the inside at mid-turn
// (0.75 m from the inner turn lane's centre). The best path jumps from T0 to T1 and back; the connected one,
// L0 -> T0 -> X1, is the turn (and, the fallback changing no lanes in the junction, no ll / lr from L0 to T1).
TEST_F(ConnectedPaths, CornerCutOfADualLeftTurnIsATurnOnTheOwnTurnLane) {
  for (unsigned seed = 0; seed <= 5; ++seed) {
    const TrackLabels labels = label("dualturn", "corner_cut_dual_left", seed);
    ASSERT_TRUE(labels.labelable) << "seed " << seed << ": " << labels.reason_detail;
    EXPECT_EQ(data::format_sequence(labels.ordered), "c,tl,c") << "seed " << seed;
    EXPECT_EQ(lane_sequence("dualturn", labels), (Ids{"71", "73", "75"})) << "seed " << seed;
    EXPECT_EQ(lanes_with("dualturn", labels, data::Action::turn_left), (Ids{"73"})) << "seed " << seed;
  }
}

// A left turn from S_in onto W_out taken late and tight, on an arc of 7 m instead of the lane's 13.75 m: 2.8 m
// outside the turn lane 305 at mid-turn, then on the straight lane 307's line. The best path jumps from 304
// (straight) to 307; the connected one, S_in -> 305 -> W_out, is the turn.
TEST_F(ConnectedPaths, LateTightLeftTurnIsATurnOnTheTurnLane) {
  for (unsigned seed = 0; seed <= 5; ++seed) {
    const TrackLabels labels = label("junction", "late_tight_turn_left", seed);
    ASSERT_TRUE(labels.labelable) << "seed " << seed << ": " << labels.reason_detail;
    EXPECT_EQ(data::format_sequence(labels.ordered), "c,tl,c") << "seed " << seed;
    EXPECT_EQ(lane_sequence("junction", labels), (Ids{"103", "305", "201"})) << "seed " << seed;
    EXPECT_EQ(lanes_with("junction", labels, data::Action::turn_left), (Ids{"305"})) << "seed " << seed;
  }
}

// The right turn onto E_out on 4.5 m instead of 10.25 m (2.4 m outside lane 306, then on the straight lane 301's
// line).
TEST_F(ConnectedPaths, LateTightRightTurnIsATurnOnTheTurnLane) {
  for (unsigned seed = 0; seed <= 5; ++seed) {
    const TrackLabels labels = label("junction", "late_tight_turn_right", seed);
    ASSERT_TRUE(labels.labelable) << "seed " << seed << ": " << labels.reason_detail;
    EXPECT_EQ(data::format_sequence(labels.ordered), "c,tr,c") << "seed " << seed;
    EXPECT_EQ(lane_sequence("junction", labels), (Ids{"103", "306", "202"})) << "seed " << seed;
    EXPECT_EQ(lanes_with("junction", labels, data::Action::turn_right), (Ids{"306"})) << "seed " << seed;
  }
}

// (b) Along A's line until x = 80, then over to B's by x = 100 (B itself moves over between 60 and 90): up to 2.6 m
// from B's centre. The best path jumps from A to B; the connected one is P -> B -> B2, cruise.
TEST_F(ConnectedPaths, DriftBetweenForkSiblingsKeepsTheConnectedLane) {
  for (unsigned seed = 0; seed <= 5; ++seed) {
    const TrackLabels labels = label("roads", "drift_between_siblings", seed);
    ASSERT_TRUE(labels.labelable) << "seed " << seed << ": " << labels.reason_detail;
    EXPECT_EQ(data::format_sequence(labels.ordered), "c") << "seed " << seed;
    EXPECT_EQ(lane_sequence("roads", labels), (Ids{"11", "14", "15"})) << "seed " << seed;
  }
}

// (c) A U-turn inside the box from W_in back onto W_out (the map has no u-turn lane): no connected lane sequence
// leads back, and staying on W_in (3.5 m away, driving against it) is no explanation.
TEST_F(ConnectedPaths, UTurnWithoutAUTurnLaneStaysUnconnected) {
  for (unsigned seed = 0; seed <= 5; ++seed) {
    const TrackLabels labels = label("junction", "uturn_in_the_box", seed);
    EXPECT_FALSE(labels.labelable) << "seed " << seed;
    EXPECT_EQ(labels.reason, NotLabelableReason::unconnected) << labels.reason_detail;
    EXPECT_TRUE(labels.reason_detail.starts_with("unconnected transition from lane")) << labels.reason_detail;
    EXPECT_NE(labels.reason_detail.find("the best connected path"), std::string::npos) << labels.reason_detail;
    EXPECT_TRUE(labels.ordered.empty());
  }
  // With the distance bounds out of the way, it is the direction that refuses the connected path.
  LabelerParams loose;
  loose.lanes.connected_max_outside_m = 100;
  loose.lanes.connected_max_outside_s = 100;
  const TrackLabels labels = label("junction", "uturn_in_the_box", 0, loose);
  EXPECT_FALSE(labels.labelable);
  EXPECT_NE(labels.reason_detail.find("drives against lane"), std::string::npos) << labels.reason_detail;
}

// (d) Eastbound along the westbound one-way street: every lane sequence connects (O2 -> O1 is a predecessor link),
// but none in the direction of travel. Before issue 9 this was cruise (wrong_way_min_s = 0 keeps that rule).
TEST_F(ConnectedPaths, WrongWayOnAOneWayStreetIsNotLabelable) {
  for (unsigned seed = 0; seed <= 5; ++seed) {
    const TrackLabels labels = label("oneway", "wrong_way_on_a_one_way_street", seed);
    EXPECT_FALSE(labels.labelable) << "seed " << seed;
    EXPECT_EQ(labels.reason, NotLabelableReason::wrong_way) << labels.reason_detail;
    EXPECT_EQ(to_string(NotLabelableReason::wrong_way), "wrong way");
    EXPECT_TRUE(labels.reason_detail.starts_with("wrong way: no lane sequence in the direction of travel"))
        << labels.reason_detail;
    EXPECT_NE(labels.reason_detail.find("drives against lane 42"), std::string::npos) << labels.reason_detail;
  }
  LabelerParams before;
  before.lanes.wrong_way_min_s = 0;
  const TrackLabels old_rule = label("oneway", "wrong_way_on_a_one_way_street", 0, before);
  ASSERT_TRUE(old_rule.labelable) << old_rule.reason_detail;
  EXPECT_EQ(data::format_sequence(old_rule.ordered), "c");
}

// (e) Real jumps onto a road with no link, one per bound: 6 m away (the old road is out of the 5 m candidate radius,
// no connected sequence at all), 4.5 m (within the radius, but 2.75 m outside the lane), 3.5 m (1.75 m outside, for
// the rest of the track).
TEST_F(ConnectedPaths, JumpsBetweenRoadsWithNoLinkStayUnconnected) {
  const std::vector<std::pair<const char*, const char*>> cases = {
      {"jump_to_a_road_6m_away", "no connected lane sequence through the lanes within 5 m explains the track"},
      {"jump_to_a_road_4_5m_away", "m outside lane"},
      {"jump_to_a_lane_3_5m_away_with_no_link", "stays outside its lanes for"},
  };
  for (const auto& [track, why] : cases) {
    for (unsigned seed = 0; seed <= 5; ++seed) {
      const TrackLabels labels = label("roads", track, seed);
      EXPECT_FALSE(labels.labelable) << track << ", seed " << seed;
      EXPECT_EQ(labels.reason, NotLabelableReason::unconnected) << track << ": " << labels.reason_detail;
      // Noise can move the 3.5 m case's refusal from the time bound to the distance bound (2.0 m outside).
      EXPECT_NE(labels.reason_detail.find(seed == 0 ? why : "connected"), std::string::npos)
          << track << ", seed " << seed << ": " << labels.reason_detail;
    }
  }
  // Each bound is what refuses its case: loosened, the connected path (cruise on the old road) is taken.
  LabelerParams far_out;
  far_out.lanes.connected_max_outside_m = 3.0;
  far_out.lanes.connected_max_outside_s = 100;
  EXPECT_TRUE(label("roads", "jump_to_a_road_4_5m_away", 0, far_out).labelable);
  LabelerParams long_out;
  long_out.lanes.connected_max_outside_s = 100;
  EXPECT_TRUE(label("roads", "jump_to_a_lane_3_5m_away_with_no_link", 0, long_out).labelable);
  EXPECT_FALSE(label("roads", "jump_to_a_road_6m_away", 0, far_out).labelable);
}

// (f) The paper's rule (connected_fallback = false): the corner cut is rejected at the jump from T0 to T1 and the
// late turn at the one from 304 to 307, as before issue 9, and the detail says nothing about a connected path.
TEST_F(ConnectedPaths, WithoutTheFallbackCornerCutsAreRejectedAsBefore) {
  LabelerParams paper;
  paper.lanes.connected_fallback = false;
  const TrackLabels labels = label("dualturn", "corner_cut_dual_left", 0, paper);
  EXPECT_FALSE(labels.labelable);
  EXPECT_EQ(labels.reason, NotLabelableReason::unconnected);
  EXPECT_TRUE(labels.reason_detail.starts_with("unconnected transition from lane 73 to lane 74"))
      << labels.reason_detail;
  EXPECT_EQ(labels.reason_detail.find("connected path"), std::string::npos) << labels.reason_detail;
  EXPECT_TRUE(labels.steps.front().lane.has_value());  // the best path's lanes stay as a diagnostic
  const TrackLabels late = label("junction", "late_tight_turn_left", 0, paper);
  EXPECT_FALSE(late.labelable);
  EXPECT_TRUE(late.reason_detail.starts_with("unconnected transition from lane 304 to lane 307")) << late.reason_detail;
}

// A turn driven on the lane's centre never needed the fallback: same labels with it off.
TEST_F(ConnectedPaths, ATurnOnItsLaneIsTheSameWithOrWithoutTheFallback) {
  LabelerParams paper;
  paper.lanes.connected_fallback = false;
  const TrackLabels with = label("junction", "turn_left_on_the_lane");
  const TrackLabels without = label("junction", "turn_left_on_the_lane", 0, paper);
  ASSERT_TRUE(with.labelable) << with.reason_detail;
  EXPECT_EQ(data::format_sequence(with.ordered), "c,tl,c");
  ASSERT_EQ(with.steps.size(), without.steps.size());
  for (std::size_t k = 0; k < with.steps.size(); ++k) {
    EXPECT_EQ(with.steps[k].lane, without.steps[k].lane) << k;
    EXPECT_EQ(with.steps[k].action, without.steps[k].action) << k;
    EXPECT_EQ(with.steps[k].confidence, without.steps[k].confidence) << k;
  }
}

TEST(ConnectedPathParams, AreValidatedAndRoundTripThroughJson) {
  const auto rejects = [](auto set, const char* key) {
    LabelerParams p;
    set(p.lanes);
    try {
      p.validate();
    } catch (const ConfigError& e) {
      return std::string(e.what()).find(key) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(
      rejects([](LaneAssignmentParams& l) { l.connected_max_outside_m = -1; }, "lanes.connected_max_outside_m"));
  EXPECT_TRUE(
      rejects([](LaneAssignmentParams& l) { l.connected_max_outside_s = 1e9; }, "lanes.connected_max_outside_s"));
  EXPECT_TRUE(rejects([](LaneAssignmentParams& l) { l.wrong_way_min_s = -0.5; }, "lanes.wrong_way_min_s"));
  const LabelerParams defaults;
  EXPECT_TRUE(defaults.lanes.connected_fallback);
  EXPECT_EQ(defaults.lanes.connected_max_outside_m, 2.0);
  EXPECT_EQ(defaults.lanes.connected_max_outside_s, 2.0);
  EXPECT_EQ(defaults.lanes.wrong_way_min_s, 0.5);
  const LabelerParams p = labeler_params_from_json(nlohmann::json::parse(
      R"({"lanes": {"connected_fallback": false, "connected_max_outside_m": 1.5, "connected_max_outside_s": 3,
                    "wrong_way_min_s": 0}})"));
  EXPECT_FALSE(p.lanes.connected_fallback);
  EXPECT_EQ(p.lanes.connected_max_outside_m, 1.5);
  EXPECT_EQ(p.lanes.connected_max_outside_s, 3.0);
  EXPECT_EQ(p.lanes.wrong_way_min_s, 0.0);
  EXPECT_EQ(to_json(labeler_params_from_json(to_json(p))), to_json(p));
  EXPECT_THROW(labeler_params_from_json(nlohmann::json::parse(R"({"lanes": {"connected_fallback": 1}})")), ConfigError);
}

}  // namespace
}  // namespace actseq::labeler
