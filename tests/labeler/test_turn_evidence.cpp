// Labeler failure class 1 of issue 9: a step on a turn lane is a turn only where the turn is backed by what the vehicle
// covers. Tracks that start on a turn lane's straight tail, end on its straight head or at a fan-out of successors
// are cruise; real turns, short ones in the middle and ones the track starts halfway round, keep their labels.
// Fixtures: a hand-made Argoverse 2 log map and one Argoverse CSV per track
// (tests/fixtures/labeler_turn_evidence/make_fixtures.py), plus the junction chain map of class 4
// (tests/fixtures/av2_turn_chain/make_fixtures.py).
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
constexpr Action c = Action::cruise, tl = Action::turn_left, tr = Action::turn_right;

// The map of the fixtures (lane ids as in the JSON), three junctions far apart, lanes 3.5 m wide:
//
// Site 1, fan-out at (0, 0): 102, 104 and 106 all start where 101 ends.
//                           ^ 105
//                      104 /   left turn: 12 m straight head at +5 degrees, then radius 12 m
//   101 ==============> *===========> 102 (straight) ====> 103
//                        \ 106         right turn: 12 m straight head at -5 degrees, then radius 9 m
//                         v 107
// Site 2, merge at (300, 0): the right turn 205 from the south ends in a 21 m straight tail, 4 degrees off 202,
// that runs beside 202 into their common successor 203.
//   201 ======> *=========== 202 (straight) ==========> * 203 ====>
//             (300,0)                          ______/ (336,0)
//                    ^ 204 -> 205 (radius 9) _/ tail
// Site 3, at (600, 0): 301 -> 304, a short right turn (radius 5 m, 90 degrees, 7.9 m) -> 305 south; 302 straight.
const std::filesystem::path kFolder = std::filesystem::path(TEST_DATA_DIR) / "labeler_turn_evidence";

std::filesystem::path track_file(const std::filesystem::path& folder, const char* name) {
  std::filesystem::path path = folder / name;
  path += ".csv";  // (not std::string + ".csv": GCC 12 warns falsely about it)
  return path;
}

// The track of one fixture, clean and with 0.1 m of noise (seeds 1..5): every run must give `expected`.
void expect_ordered(const map::LaneGraph& graph, const std::filesystem::path& folder, const char* name,
                    const Seq& expected, const LabelerParams& params = {}) {
  const data::Track clean = data::read_argoverse_csv(track_file(folder, name)).tracks.at(0);
  for (unsigned seed = 0; seed <= 5; ++seed) {
    const data::Track track = seed == 0 ? clean : test::with_noise(clean, 0.1, seed);
    const TrackLabels labels = label_track(graph, track, params);
    ASSERT_TRUE(labels.labelable) << name << ": " << labels.reason_detail;
    EXPECT_EQ(data::format_sequence(labels.ordered), data::format_sequence(expected))
        << name << ", seed " << seed << " (0 = clean)";
  }
}

std::string ordered_with(const map::LaneGraph& graph, const std::filesystem::path& folder, const char* name,
                         const LabelerParams& params) {
  const data::Track track = data::read_argoverse_csv(track_file(folder, name)).tracks.at(0);
  const TrackLabels labels = label_track(graph, track, params);
  return labels.labelable ? data::format_sequence(labels.ordered) : "not labelable: " + labels.reason_detail;
}

class TurnEvidence : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    graph_ =
        new map::LaneGraph(map::read_argoverse2_json(kFolder / "log_map_archive_turn-evidence____TST_city_9.json"));
  }
  static void TearDownTestSuite() { delete graph_; }
  static void expect(const char* name, const Seq& expected) { expect_ordered(*graph_, kFolder, name, expected); }
  static map::LaneGraph* graph_;
};
map::LaneGraph* TurnEvidence::graph_ = nullptr;

// (a) Seen first 5 m into the right turn's straight tail: the turn happened before the track began.
TEST_F(TurnEvidence, StartOnAStraightTailIsCruise) { expect("start_on_a_straight_tail", {c}); }

// (b) Seen last 9 m into the left turn's straight head, before it curves: the vehicle has not turned (yet).
TEST_F(TurnEvidence, EndOnAStraightHeadIsCruise) { expect("end_on_a_straight_head", {c}); }

// (c) Straight on, 0.9 m right of the straight lane's centre, seen last 9 m past the point the three successors fan
// out of: the right turn's head is nearer than the straight lane, but nothing turned.
TEST_F(TurnEvidence, EndAtAFanOutIsCruise) { expect("end_at_a_fan_out", {c}); }

// (d) A whole short right turn (7.9 m, about 1.1 s) in the middle of the track keeps its label.
TEST_F(TurnEvidence, ShortTurnInTheMiddleIsATurn) { expect("short_turn_in_the_middle", {c, tr, c}); }

// (e) Seen first halfway round the right turn: 45 degrees of it are still covered, so it is a turn.
TEST_F(TurnEvidence, StartInTheMiddleOfATurnIsATurn) { expect("start_in_the_middle_of_a_turn", {tr, c}); }

// The fixtures reproduce the class: with the evidence rule off (the labeler before issue 9) the three cruise tracks
// get turns.
TEST_F(TurnEvidence, WithoutEvidenceTheyWereTurns) {
  LabelerParams before;
  before.actions.turn_min_heading_deg = 0;
  EXPECT_EQ(ordered_with(*graph_, kFolder, "start_on_a_straight_tail", before), "tr,c");
  EXPECT_EQ(ordered_with(*graph_, kFolder, "end_on_a_straight_head", before), "c,tl");
  EXPECT_EQ(ordered_with(*graph_, kFolder, "end_at_a_fan_out", before), "c,tr");
}

// The threshold decides, in the turn's direction: at 50 degrees the 45 degrees left of the turn are not enough
// (and no whole turn lane is covered), while the whole short turn keeps its label at any threshold.
TEST_F(TurnEvidence, ThresholdAppliesToTheCoveredPartNotToWholeTurnLanes) {
  LabelerParams strict;
  strict.actions.turn_min_heading_deg = 50;
  EXPECT_EQ(ordered_with(*graph_, kFolder, "start_in_the_middle_of_a_turn", strict), "c");
  strict.actions.turn_min_heading_deg = 180;
  EXPECT_EQ(ordered_with(*graph_, kFolder, "short_turn_in_the_middle", strict), "c,tr,c");
}

// Class 4 end to end: a car through site f of the junction chain map turns right on the slightly curved junction
// lane (12, 15 degrees) whose connector after it carries most of the turn; the reader before issue 9 saw no turn.
// A run shorter than actions.turn_min_run_m at the track's edge keeps the lanes' label (too little of the lane to
// tell its straight end from the turn by the threshold): the straight head of (b) is 9 m. With
// actions.turn_short_run_min_share (issue 24, on by default for these Argoverse 2 lanes) the lane's shape decides
// instead: the head turns by nothing.
TEST_F(TurnEvidence, ShortRunsKeepTheLanesLabel) {
  LabelerParams long_runs_only;
  long_runs_only.actions.turn_min_run_m = 15;
  long_runs_only.actions.turn_short_run_min_share = 0;
  EXPECT_EQ(ordered_with(*graph_, kFolder, "end_on_a_straight_head", long_runs_only), "c,tl");
  EXPECT_EQ(ordered_with(*graph_, kFolder, "start_on_a_straight_tail", long_runs_only), "c");  // 19 m of tail
  long_runs_only.actions.turn_short_run_min_share = 0.5;
  EXPECT_EQ(ordered_with(*graph_, kFolder, "end_on_a_straight_head", long_runs_only), "c");
}

TEST(TurnEvidenceChain, TurnOverTheJunctionChainIsATurn) {
  const std::filesystem::path folder = std::filesystem::path(TEST_DATA_DIR) / "av2_turn_chain";
  const map::LaneGraph graph = map::read_argoverse2_json(folder / "log_map_archive_turn-chain____TST_city_4.json");
  expect_ordered(graph, folder, "through_the_chain", {c, tr, c});
  map::MapReadOptions no_chains;
  no_chains.av2_chain_max_connector_length_m = 0;
  const map::LaneGraph before =
      map::read_argoverse2_json(folder / "log_map_archive_turn-chain____TST_city_4.json", no_chains);
  EXPECT_EQ(ordered_with(before, folder, "through_the_chain", {}), "c");
}

TEST(TurnEvidenceParams, ThresholdIsValidatedAndReadFromJson) {
  LabelerParams p;
  p.actions.turn_min_heading_deg = -1;
  EXPECT_THROW(p.validate(), ConfigError);
  p.actions.turn_min_heading_deg = 181;
  try {
    p.validate();
    ADD_FAILURE() << "181 degrees accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("actions.turn_min_heading_deg"), std::string::npos) << e.what();
  }
  p = {};
  p.actions.turn_min_run_m = -2;
  EXPECT_THROW(p.validate(), ConfigError);
  EXPECT_EQ(labeler_params_from_json(nlohmann::json::parse(R"({"actions": {"turn_min_heading_deg": 20}})"))
                .actions.turn_min_heading_deg,
            20);
  EXPECT_EQ(to_json(LabelerParams{})["actions"]["turn_min_heading_deg"], LabelerParams{}.actions.turn_min_heading_deg);
}

}  // namespace
}  // namespace actseq::labeler
