// Tracks that leave an Argoverse log map's crop edge (the lane map ends, the road goes on; issue 9): by default, the
// paper's rule, not labelable (off the map); with track.label_on_map_part the part on the map is labelled and the cut
// reported. Fixtures: a hand-made Argoverse 2 log map and one Argoverse CSV per track
// (tests/fixtures/labeler_map_cut/make_fixtures.py).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "actseq/data/argoverse_csv.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/map/readers.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::labeler {
namespace {

using data::Action;

// The map of the fixtures (lane ids as in the JSON): a straight two-lane road, cropped into two pieces with a hole
// between x = 120 and x = 170. The tracks drive +x at 10 m/s; a step is off the map more than 5 m from every lane.
//
//   y=+1.75  12 (left)  ===========>            32 (left)  ===========>
//   y=-1.75  11 (right) ===========>            31 (right) ===========>
//            x=0                  x=120       x=170                  x=290
//   leaves_the_map:            x=20.5 (11) ..ll.. (12) .. x=124.5 | off the map .. x=150.5
//   drives_onto_the_map:       x=-30.5 .. off the map .. x=-5.5 | x=-4.5 (12) ..lr.. (11) .. x=89.5
//   off_the_map_in_the_middle: x=20.5 (11) .. x=124.5 | 40 steps off the map | x=165.5 (31) .. x=200.5
const std::filesystem::path kFolder = std::filesystem::path(TEST_DATA_DIR) / "labeler_map_cut";

data::Track read_track(const char* name) {
  std::filesystem::path path = kFolder / name;
  path += ".csv";  // (not std::string + ".csv": GCC 12 warns falsely about it)
  return data::read_argoverse_csv(path).tracks.at(0);
}

LabelerParams on_map_part_params() {
  LabelerParams params;
  params.track.label_on_map_part = true;
  return params;
}

class MapCutTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    graph_ = new map::LaneGraph(map::read_argoverse2_json(kFolder / "log_map_archive_map-cut____TST_city_5.json"));
  }
  static void TearDownTestSuite() { delete graph_; }

  static std::vector<Action> labelled_actions(const TrackLabels& labels) {
    std::vector<Action> out;
    for (const LabeledStep& step : labels.steps)
      if (step.action) out.push_back(*step.action);
    return out;
  }
  // Steps [first, end) have a lane and an action, every other step neither.
  static void expect_labelled_exactly(const TrackLabels& labels, std::size_t first, std::size_t end) {
    for (std::size_t k = 0; k < labels.steps.size(); ++k) {
      const bool inside = k >= first && k < end;
      EXPECT_EQ(labels.steps[k].action.has_value(), inside) << "step " << k;
      EXPECT_EQ(labels.steps[k].lane.has_value(), inside) << "step " << k;
    }
  }
  std::string lane_id(const LabeledStep& step) const { return graph_->lane(step.lane.value()).external_id; }

  static map::LaneGraph* graph_;
};
map::LaneGraph* MapCutTest::graph_ = nullptr;

// The paper's rule stays the default: a track that leaves the map for longer than a glitch is not labelable at all.
TEST_F(MapCutTest, ByDefaultEveryTrackLeavingTheMapIsOffTheMap) {
  for (const char* name : {"leaves_the_map", "drives_onto_the_map", "off_the_map_in_the_middle"}) {
    const TrackLabels labels = label_track(*graph_, read_track(name), LabelerParams{});
    EXPECT_FALSE(labels.labelable) << name;
    EXPECT_EQ(labels.reason, NotLabelableReason::off_map) << name << ": " << labels.reason_detail;
    EXPECT_FALSE(labels.map_cut.has_value()) << name;
    EXPECT_TRUE(labelled_actions(labels).empty()) << name;
    EXPECT_TRUE(labels.ordered.empty()) << name;
  }
}

// Lane 11, a change to 12 from 2 s to 5 s, then 30 m past the crop edge: the 105 steps on the map are c, ll, c, the
// 26 after x = 125 have no lane and no action.
TEST_F(MapCutTest, TrackLeavingTheMapGetsTheLabelsOfItsPartOnTheMap) {
  const TrackLabels labels = label_track(*graph_, read_track("leaves_the_map"), on_map_part_params());
  ASSERT_TRUE(labels.labelable) << labels.reason_detail;
  ASSERT_TRUE(labels.map_cut.has_value());
  EXPECT_EQ(labels.map_cut->first_step, 0u);
  EXPECT_EQ(labels.map_cut->end_step, 105u);
  EXPECT_EQ(labels.map_cut->cut_at_start, 0u);
  EXPECT_EQ(labels.map_cut->cut_at_end, 26u);
  EXPECT_NE(labels.map_cut->detail.find("steps 0-104 of 131"), std::string::npos) << labels.map_cut->detail;
  EXPECT_NE(labels.map_cut->detail.find("26 steps at the end"), std::string::npos) << labels.map_cut->detail;
  EXPECT_FALSE(every_step_labelled(labels));
  expect_labelled_exactly(labels, 0, 105);
  EXPECT_EQ(data::format_sequence(labels.ordered), "c,ll,c");
  EXPECT_EQ(labels.ordered, data::ordered_sequence(labelled_actions(labels)));
  const std::vector<Action> actions = labelled_actions(labels);
  EXPECT_NEAR(test::first_step(actions, Action::change_left), 20, 3);  // the move: 2 s .. 5 s
  EXPECT_NEAR(test::last_step(actions, Action::change_left), 50, 3);
  EXPECT_EQ(lane_id(labels.steps[0]), "11");
  EXPECT_EQ(lane_id(labels.steps[104]), "12");
  ASSERT_EQ(labels.lane_changes.size(), 1u);
  EXPECT_EQ(labels.lane_changes[0].side, +1);
}

// From 30 m before the map's start onto lane 12, then a change to 11 from 5 s to 8 s: 26 steps cut at the start,
// and the step indices of the labels are the track's (the lane change's switch step too).
TEST_F(MapCutTest, TrackDrivingOntoTheMapGetsTheLabelsOfItsPartOnTheMap) {
  const TrackLabels labels = label_track(*graph_, read_track("drives_onto_the_map"), on_map_part_params());
  ASSERT_TRUE(labels.labelable) << labels.reason_detail;
  ASSERT_TRUE(labels.map_cut.has_value());
  EXPECT_EQ(labels.map_cut->first_step, 26u);
  EXPECT_EQ(labels.map_cut->end_step, 121u);
  EXPECT_EQ(labels.map_cut->cut_at_start, 26u);
  EXPECT_EQ(labels.map_cut->cut_at_end, 0u);
  EXPECT_NE(labels.map_cut->detail.find("26 steps at the start"), std::string::npos) << labels.map_cut->detail;
  expect_labelled_exactly(labels, 26, 121);
  EXPECT_EQ(data::format_sequence(labels.ordered), "c,lr,c");
  EXPECT_EQ(lane_id(labels.steps[26]), "12");
  EXPECT_EQ(lane_id(labels.steps[120]), "11");
  ASSERT_EQ(labels.lane_changes.size(), 1u);
  ASSERT_TRUE(labels.lane_changes[0].switch_step.has_value());
  EXPECT_NEAR(static_cast<double>(*labels.lane_changes[0].switch_step), 65, 3);  // mid-move at 6.5 s
  EXPECT_EQ(labels.steps[*labels.lane_changes[0].switch_step - 1].action, Action::change_right);
}

// Detector noise moves the cut by a step at most and keeps the labels.
TEST_F(MapCutTest, NoisyTracksKeepTheirCutAndLabels) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const TrackLabels leaving =
        label_track(*graph_, test::with_noise(read_track("leaves_the_map"), 0.1, seed), on_map_part_params());
    ASSERT_TRUE(leaving.labelable && leaving.map_cut) << "seed " << seed << ": " << leaving.reason_detail;
    EXPECT_NEAR(static_cast<double>(leaving.map_cut->end_step), 105, 1) << "seed " << seed;
    EXPECT_EQ(data::format_sequence(leaving.ordered), "c,ll,c") << "seed " << seed;
    const TrackLabels arriving =
        label_track(*graph_, test::with_noise(read_track("drives_onto_the_map"), 0.1, seed), on_map_part_params());
    ASSERT_TRUE(arriving.labelable && arriving.map_cut) << "seed " << seed << ": " << arriving.reason_detail;
    EXPECT_NEAR(static_cast<double>(arriving.map_cut->first_step), 26, 1) << "seed " << seed;
    EXPECT_EQ(data::format_sequence(arriving.ordered), "c,lr,c") << "seed " << seed;
  }
}

// Off the map for 40 steps between two pieces of the map: no part to cut away, the track stays off the map.
TEST_F(MapCutTest, TrackOffTheMapInItsMiddleStaysOffTheMap) {
  const TrackLabels labels = label_track(*graph_, read_track("off_the_map_in_the_middle"), on_map_part_params());
  EXPECT_FALSE(labels.labelable);
  EXPECT_EQ(labels.reason, NotLabelableReason::off_map);
  EXPECT_NE(labels.reason_detail.find("for 40 steps"), std::string::npos) << labels.reason_detail;
  EXPECT_FALSE(labels.map_cut.has_value());
  EXPECT_TRUE(labelled_actions(labels).empty());
}

// The last 3 s of leaves_the_map: 0.4 s on the map (x = 120.5 .. 124.5), then off it. Too short to label, as a track
// of 0.4 s would be.
TEST_F(MapCutTest, PartOnTheMapShorterThanMinDurationStaysOffTheMap) {
  data::Track track = read_track("leaves_the_map");
  track.samples.erase(track.samples.begin(), track.samples.begin() + 100);
  ASSERT_GE(track.duration_s(), LabelerParams{}.track.min_duration_s);
  const TrackLabels labels = label_track(*graph_, track, on_map_part_params());
  EXPECT_FALSE(labels.labelable);
  EXPECT_EQ(labels.reason, NotLabelableReason::off_map);
  EXPECT_NE(labels.reason_detail.find("lasts 0.40 s"), std::string::npos) << labels.reason_detail;
  EXPECT_TRUE(labelled_actions(labels).empty());
  // The same with a longer minimum on the whole track: 10.4 s on the map against 11 s.
  LabelerParams longer = on_map_part_params();
  longer.track.min_duration_s = 11;
  const TrackLabels whole = label_track(*graph_, read_track("leaves_the_map"), longer);
  EXPECT_FALSE(whole.labelable);
  EXPECT_EQ(whole.reason, NotLabelableReason::off_map);
  EXPECT_NE(whole.reason_detail.find("lasts 10.40 s"), std::string::npos) << whole.reason_detail;
}

// Two steps past the edge are a glitch (lanes.max_off_map_steps): bridged as before, nothing cut, with the option
// or without.
TEST_F(MapCutTest, AGlitchAtTheEndIsBridgedNotCut) {
  data::Track track = read_track("leaves_the_map");
  track.samples.resize(107);  // steps 105 and 106 off the map
  for (const LabelerParams& params : {LabelerParams{}, on_map_part_params()}) {
    const TrackLabels labels = label_track(*graph_, track, params);
    ASSERT_TRUE(labels.labelable) << labels.reason_detail;
    EXPECT_FALSE(labels.map_cut.has_value());
    EXPECT_TRUE(every_step_labelled(labels));
    EXPECT_EQ(data::format_sequence(labels.ordered), "c,ll,c");
  }
}

}  // namespace
}  // namespace actseq::labeler
