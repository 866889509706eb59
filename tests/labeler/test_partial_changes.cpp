// Labeler failure class 3 of issue 9: a lane change cut by the track's start or end needs evidence that the vehicle
// leaves its lane; in-lane wander, drift towards the line and corner cutting are cruise. Fixtures: a hand-made
// Argoverse 2 log map and one Argoverse CSV per track (tests/fixtures/labeler_partial_changes/make_fixtures.py).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/map/readers.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::labeler {
namespace {

using data::Action;
using Seq = std::vector<Action>;
constexpr Action c = Action::cruise, ll = Action::change_left, lr = Action::change_right;

// The map of the fixtures (lane ids as in the JSON), a two-lane road that bends left after x = 150:
//
//   y=+1.75  12 (left)  =================> 22 (left)    _/  bend: 60 degrees, radius 60 m
//   y=-1.75  11 (right) =================> 21 (right) _/
//            x=0                         x=150
const std::filesystem::path kFolder = std::filesystem::path(TEST_DATA_DIR) / "labeler_partial_changes";

std::filesystem::path track_file(const char* name) {
  std::filesystem::path path = kFolder / name;
  path += ".csv";  // (not std::string + ".csv": GCC 12 warns falsely about it)
  return path;
}

class PartialChanges : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    graph_ =
        new map::LaneGraph(map::read_argoverse2_json(kFolder / "log_map_archive_partial-changes____TST_city_3.json"));
  }
  static void TearDownTestSuite() { delete graph_; }

  // The track of one fixture, clean and with 0.1 m of noise (seeds 1..5): every run must give `expected`.
  static void expect_ordered(const char* name, const Seq& expected, const LabelerParams& params = {}) {
    const data::Track clean = data::read_argoverse_csv(track_file(name)).tracks.at(0);
    for (unsigned seed = 0; seed <= 5; ++seed) {
      const data::Track track = seed == 0 ? clean : test::with_noise(clean, 0.1, seed);
      const TrackLabels labels = label_track(*graph_, track, params);
      ASSERT_TRUE(labels.labelable) << name << ": " << labels.reason_detail;
      EXPECT_EQ(data::format_sequence(labels.ordered), data::format_sequence(expected))
          << name << ", seed " << seed << " (0 = clean)";
    }
  }
  static map::LaneGraph* graph_;
};
map::LaneGraph* PartialChanges::graph_ = nullptr;

// 1.0 m left of its lane centre at the first sample, back on it 2 s later: a driver's wander, not the end of a
// change from lane 12 (which would have started 3.5 m further left).
TEST_F(PartialChanges, WanderBackToTheCentreIsCruise) { expect_ordered("wander_back_to_centre", {c}); }

// On the centre, then 0.9 m towards the lane line over the last 2.5 s: the vehicle never leaves its lane.
TEST_F(PartialChanges, DriftTowardsTheLineIsCruise) { expect_ordered("drift_towards_the_line", {c}); }

// Into the left bend on the right lane, pulled 1.2 m towards the inside (lane 22's side) when the track ends.
TEST_F(PartialChanges, CuttingTheBendIsCruise) { expect_ordered("cutting_the_bend", {c}); }

// Real changes cut by the track still count: 1.8 m of 3.5 m covered at 1 m/s when the track ends, and the last
// 1.5 m of a change that began 2 s before the track.
TEST_F(PartialChanges, LaneChangeCutByTheEndIsStillAChange) { expect_ordered("lane_change_cut_by_the_end", {c, ll}); }
TEST_F(PartialChanges, LaneChangeCutByTheStartIsStillAChange) {
  expect_ordered("lane_change_cut_by_the_start", {lr, c});
}

std::string ordered_with(const map::LaneGraph& graph, const char* name, const LabelerParams& params) {
  const data::Track track = data::read_argoverse_csv(track_file(name)).tracks.at(0);
  return data::format_sequence(label_track(graph, track, params).ordered);
}

// The fixtures reproduce the class: with the gates before issue 9 (speed 0.35 m/s, no share, edge offset 0.25 m) the
// drift, the wander and the corner cut are lane changes.
TEST_F(PartialChanges, TheGatesBeforeCalledThemLaneChanges) {
  LabelerParams before;
  before.actions.min_lateral_speed_mps = 0.35;
  before.actions.partial_min_share = 0;
  before.actions.partial_bend_min_share = 0;
  before.actions.partial_min_offset_m = 0.25;
  EXPECT_EQ(ordered_with(*graph_, "drift_towards_the_line", before), "c,ll");
  EXPECT_EQ(ordered_with(*graph_, "wander_back_to_centre", before), "lr,c");
  EXPECT_EQ(ordered_with(*graph_, "cutting_the_bend", before), "c,ll");
}

// Each rule on its own: at the old speed gate the shares (0.3, 0.5 in the bend) keep all three cruise; with the
// bend's share at the plain 0.3 the corner cut (1.2 m, about a third of the way) is a change again.
TEST_F(PartialChanges, TheSharesAloneKeepThemCruise) {
  LabelerParams shares_only;
  shares_only.actions.min_lateral_speed_mps = 0.35;
  EXPECT_EQ(ordered_with(*graph_, "drift_towards_the_line", shares_only), "c");
  EXPECT_EQ(ordered_with(*graph_, "wander_back_to_centre", shares_only), "c");
  EXPECT_EQ(ordered_with(*graph_, "cutting_the_bend", shares_only), "c");
  LabelerParams no_bend_rule = shares_only;
  no_bend_rule.actions.partial_bend_min_share = no_bend_rule.actions.partial_min_share;
  EXPECT_EQ(ordered_with(*graph_, "cutting_the_bend", no_bend_rule), "c,ll");
}

TEST(PartialChangeParams, SharesAndTheBendAngleAreValidated) {
  const auto rejects = [](auto set, const char* key) {
    LabelerParams p;
    set(p.actions);
    try {
      p.validate();
    } catch (const ConfigError& e) {
      return std::string(e.what()).find(key) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(rejects([](ActionParams& a) { a.partial_min_share = 1.5; }, "actions.partial_min_share"));
  EXPECT_TRUE(rejects([](ActionParams& a) { a.partial_bend_min_share = -0.1; }, "actions.partial_bend_min_share"));
  EXPECT_TRUE(rejects([](ActionParams& a) { a.partial_bend_min_deg = 200; }, "actions.partial_bend_min_deg"));
  EXPECT_NO_THROW(LabelerParams{}.validate());
  EXPECT_EQ(labeler_params_from_json(nlohmann::json::parse(R"({"actions": {"partial_min_share": 0.5}})"))
                .actions.partial_min_share,
            0.5);
}

}  // namespace
}  // namespace actseq::labeler
