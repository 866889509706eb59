// Labeler class 1 of issue 24: a standing vehicle is one observation. A left-turner that waits 107 s at SUMO's internal
// waiting point of a priority junction, 0.6 m off the straight lane sharing its entry, is labelled tl for its wait;
// before the rule, a drifting detector bias piled up over 1,000 standing samples gave the straight lane the first
// 23 s (c). Fixture: tests/fixtures/labeler_standing_turn/ (README.md: the SUMO run it is cut from).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/map/readers.hpp"

namespace actseq::labeler {
namespace {

const std::filesystem::path kFolder = std::filesystem::path(TEST_DATA_DIR) / "labeler_standing_turn";

// Truth action per timestamp (tenths of a second) from waiting_left_turner_truth.csv (TIMESTAMP,LANE_ID,ACTION).
std::map<long, std::string> read_truth() {
  std::ifstream in(kFolder / "waiting_left_turner_truth.csv");
  std::map<long, std::string> truth;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const auto first = line.find(',');
    const auto last = line.rfind(',');
    truth[std::lround(std::stod(line.substr(0, first)) * 10)] = line.substr(last + 1);
  }
  return truth;
}

struct TurnSteps {
  int truth = 0, labelled = 0, both = 0;
};

TurnSteps left_turn_steps(const LabelerParams& params) {
  static const map::LaneGraph graph = map::read_sumo_net(kFolder / "priority_pair-seed-3.net.xml");
  static const data::Track track = data::read_argoverse_csv(kFolder / "waiting_left_turner.csv").tracks.at(0);
  static const std::map<long, std::string> truth = read_truth();
  const TrackLabels labels = label_track(graph, track, params);
  EXPECT_TRUE(labels.labelable) << labels.reason_detail;
  TurnSteps steps;
  for (std::size_t k = 0; k < labels.steps.size(); ++k) {
    const bool truth_tl = truth.at(std::lround(track.samples[k].t_s * 10)) == "tl";
    const bool label_tl = labels.steps[k].action == data::Action::turn_left;
    steps.truth += truth_tl;
    steps.labelled += label_tl;
    steps.both += truth_tl && label_tl;
  }
  return steps;
}

TEST(StandingEvidence, WaitingLeftTurnerIsATurnForItsWait) {
  const TurnSteps steps = left_turn_steps(LabelerParams{});
  ASSERT_EQ(steps.truth, 1067);
  EXPECT_GE(steps.both, 0.95 * steps.truth) << steps.both << " of " << steps.truth << " tl steps";
  EXPECT_GE(steps.both, 0.99 * steps.labelled) << steps.labelled - steps.both << " extra tl steps";
}

// The fixture reproduces the class: with every standing sample counted fully, the first 23 s of the wait are c.
TEST(StandingEvidence, WithoutTheRuleTheWaitBeganOnTheStraightLane) {
  LabelerParams before;
  before.lanes.standing_speed_mps = 0;
  const TurnSteps steps = left_turn_steps(before);
  EXPECT_LT(steps.both, 0.85 * steps.truth) << steps.both << " of " << steps.truth << " tl steps";
}

TEST(StandingEvidence, SpeedIsValidatedAndReadFromJson) {
  LabelerParams p;
  p.lanes.standing_speed_mps = -0.1;
  try {
    p.validate();
    ADD_FAILURE() << "a negative standing speed accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("lanes.standing_speed_mps"), std::string::npos) << e.what();
  }
  EXPECT_EQ(labeler_params_from_json(nlohmann::json::parse(R"({"lanes": {"standing_speed_mps": 0}})"))
                .lanes.standing_speed_mps,
            0);
}

}  // namespace
}  // namespace actseq::labeler
