// Labeler class 2 of issue 24: a track seen only on the first or last few metres of a junction lane, whose turn lies
// beyond the visible part, is not given the turn. Fixtures: a hand-made Argoverse 2 log map with short straight heads
// and tails, a fan-out of four lanes from one point (two left turns sharing the entry) and a T-junction, and 71
// tracks with what a careful reader says of each (tests/fixtures/labeler_turn_edges/make_fixtures.py, expected.csv).
// The rule, actions.turn_short_run_min_share, is on by default for lanes whose turn the map derives from their shape
// (Argoverse 2) and off for declared turns (SUMO, Argoverse 1; params.hpp says why).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "actseq/data/argoverse_csv.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/map/readers.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::labeler {
namespace {

const std::filesystem::path kFolder = std::filesystem::path(TEST_DATA_DIR) / "labeler_turn_edges";

struct Case {
  std::string expected;  // ordered actions, "c,tl"
  std::string what;
};

// expected.csv: TRACK_ID,EXPECTED (space-separated actions),CASE (the rest of the line).
std::map<std::string, Case> read_expected() {
  std::ifstream in(kFolder / "expected.csv");
  std::map<std::string, Case> cases;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const auto first = line.find(',');
    const auto second = line.find(',', first + 1);
    std::string expected = line.substr(first + 1, second - first - 1);
    for (char& ch : expected)
      if (ch == ' ') ch = ',';
    cases[line.substr(0, first)] = Case{expected, line.substr(second + 1)};
  }
  return cases;
}

class TurnEdges : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    graph_ = new map::LaneGraph(map::read_argoverse2_json(kFolder / "log_map_archive_turn-edges____TST_city_24.json"));
    scene_ = new data::Scene(data::read_argoverse_csv(kFolder / "tracks.csv"));
  }
  static void TearDownTestSuite() {
    delete graph_;
    delete scene_;
  }

  static std::string ordered(const data::Track& track, const LabelerParams& params) {
    const TrackLabels labels = label_track(*graph_, track, params);
    return labels.labelable ? data::format_sequence(labels.ordered) : "not labelable: " + labels.reason_detail;
  }
  static const data::Track& track(const std::string& id) {
    for (const data::Track& t : scene_->tracks)
      if (t.id == id) return t;
    throw std::runtime_error("no track " + id);
  }

  // Share of (track, run) pairs that give the expected sequence: each track clean and with 0.1 m of noise (seeds
  // 1-3). The disagreements are listed in `misses`.
  static double agreement(const LabelerParams& params, std::vector<std::string>& misses) {
    const std::map<std::string, Case> cases = read_expected();
    EXPECT_EQ(cases.size(), scene_->tracks.size());
    int agreed = 0, runs = 0;
    for (const data::Track& clean : scene_->tracks) {
      const Case& c = cases.at(clean.id);
      for (unsigned seed = 0; seed <= 3; ++seed) {
        const std::string got = ordered(seed == 0 ? clean : test::with_noise(clean, 0.1, seed), params);
        ++runs;
        if (got == c.expected)
          ++agreed;
        else
          misses.push_back(clean.id + " seed " + std::to_string(seed) + " (" + c.what + "): " + got + ", expected " +
                           c.expected);
      }
    }
    return static_cast<double>(agreed) / runs;
  }

  static map::LaneGraph* graph_;
  static data::Scene* scene_;
};
map::LaneGraph* TurnEdges::graph_ = nullptr;
data::Scene* TurnEdges::scene_ = nullptr;

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& line : lines) out += line + "\n";
  return out;
}

// Short runs decided by the lanes' shape (actions.turn_short_run_min_share, by default on Argoverse 2's lanes).
LabelerParams by_shape() {
  LabelerParams p;
  p.actions.turn_short_run_min_share = 0.5;
  return p;
}

// The goal of the issue: at least 95 % of the runs read as a careful reader reads them, with the default parameters.
TEST_F(TurnEdges, AgreesWithTheReaderOnAtLeast95Percent) {
  std::vector<std::string> misses;
  const double share = agreement(LabelerParams{}, misses);
  RecordProperty("agreement_percent", std::to_string(100 * share));
  EXPECT_GE(share, 0.95) << joined(misses);
  EXPECT_EQ(LabelerParams{}.actions.turn_short_run_min_share, by_shape().actions.turn_short_run_min_share);
}

// The fixtures reproduce the class: with every short run keeping the lanes' label (the rule before issue 24) the
// heads and tails get turns.
TEST_F(TurnEdges, BeforeTheRuleHeadsAndTailsWereTurns) {
  LabelerParams before;
  before.actions.turn_short_run_min_share = 0;
  std::vector<std::string> misses;
  const double share = agreement(before, misses);
  RecordProperty("agreement_percent", std::to_string(100 * share));
  EXPECT_LT(share, 0.8);
  EXPECT_EQ(ordered(track("head54"), before), "c,tl");  // 2.4 m into the 4 m head of site B's left turn
  EXPECT_EQ(ordered(track("tail4"), before), "tl,c");   // 1.9 m of the wide left turn's 2 m tail
}

// The rule decides by the covered part against the lane's average: the 2.4 m head and the 1.9 m tail show none of
// the turn (cruise); 18 degrees round the tight right turn, a run of 4.8 m, shows more than half its average (turn).
TEST_F(TurnEdges, ShortRunsAreDecidedByTheLanesShape) {
  const LabelerParams shape = by_shape();
  EXPECT_EQ(ordered(track("head54"), shape), "c");
  EXPECT_EQ(ordered(track("tail4"), shape), "c");
  EXPECT_EQ(ordered(track("arcend33"), shape), "c,tr");
  LabelerParams strict;  // the whole average over 4.8 m of which 2 m are the straight head: not reached
  strict.actions.turn_short_run_min_share = 1;
  EXPECT_EQ(ordered(track("arcend33"), strict), "c");
}

// The Argoverse 2 reader records that every junction lane's turn is read from its shape; the same lanes written as
// Argoverse 1 (whose turn_direction declares it) are declared turns. On declared turns the default labels are the
// labels before the rule, for every track and noise seed; turn_short_run_declared_turns applies the rule there too.
TEST_F(TurnEdges, TheRuleAppliesByDefaultOnlyToTurnsReadFromTheShape) {
  int junction_lanes = 0;
  for (const map::Lane& lane : graph_->lanes()) {
    EXPECT_EQ(lane.turn_from_shape, lane.in_intersection) << lane.external_id;
    junction_lanes += lane.in_intersection;
  }
  EXPECT_GT(junction_lanes, 0);
  const std::string declared_text = map::format_argoverse1_xml(*graph_);
  const map::LaneGraph declared = map::parse_argoverse1_xml(declared_text, "turn-edges as Argoverse 1");
  for (const map::Lane& lane : declared.lanes()) EXPECT_FALSE(lane.turn_from_shape) << lane.external_id;

  LabelerParams off;
  off.actions.turn_short_run_min_share = 0;
  const auto on_declared = [&](const data::Track& track, const LabelerParams& params) {
    const TrackLabels labels = label_track(declared, track, params);
    return labels.labelable ? data::format_sequence(labels.ordered) : "not labelable: " + labels.reason_detail;
  };
  int differing = 0;
  for (const data::Track& clean : scene_->tracks)
    for (unsigned seed = 0; seed <= 1; ++seed) {
      const data::Track track = seed == 0 ? clean : test::with_noise(clean, 0.1, seed);
      EXPECT_EQ(on_declared(track, LabelerParams{}), on_declared(track, off)) << clean.id << " seed " << seed;
      LabelerParams declared_too;
      declared_too.actions.turn_short_run_declared_turns = true;
      differing += on_declared(track, declared_too) != on_declared(track, off);
    }
  EXPECT_GT(differing, 10);  // the rule does act on these tracks once asked to
  LabelerParams declared_too;
  declared_too.actions.turn_short_run_declared_turns = true;
  EXPECT_EQ(on_declared(track("head54"), LabelerParams{}), "c,tl");
  EXPECT_EQ(on_declared(track("head54"), declared_too), "c");
}

}  // namespace
}  // namespace actseq::labeler
