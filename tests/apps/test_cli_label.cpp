// actseq label end to end: a map and an Argoverse CSV written by the test, labels.csv, summary.jsonl, plots.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "actseq/data/action.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/test/map_builders.hpp"
#include "cli_runner.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::test {
namespace {

// The 3-lane corridor of test::three_lane_corridor (rotated 0.4 rad), written as Argoverse 1 XML, and a scene:
//   AGENT  "agent"  8 s, a0 -> a1 left lane change from 2 s to 5 s (0.3 m noise)  -> c, ll, c
//   OTHERS "other"  8 s, cruising on a1                                           -> c
//   OTHERS "blip"   0.5 s                                                          -> skipped by --agents all
//   OTHERS "away"   5 s, 40 m beside the road                                      -> not labelable (off the map)
class CliLabel : public ::testing::Test {
 protected:
  void SetUp() override {
    const map::LaneGraph graph = three_lane_corridor(0.4);
    map::write_argoverse1_xml(graph, map_path);
    data::Scene scene;
    scene.city = "PIT";
    DriveSpec change{{"a0", "b0"}, 10, 10, 8, 10, 315969629.0};
    change.lateral = ramp_lane_change(2.0, 3.0, 3.5);
    auto agent = with_noise(drive(graph, change), 0.3, 42);
    agent.id = "agent";
    agent.type = data::ObjectType::agent;
    auto other = with_noise(drive(graph, {{"a1", "b1"}, 30, 11, 8, 10, 315969629.0}), 0.3, 43);
    other.id = "other";
    other.type = data::ObjectType::others;
    auto blip = drive(graph, {{"a2"}, 30, 11, 0.5, 10, 315969629.0});
    blip.id = "blip";
    blip.type = data::ObjectType::others;
    DriveSpec beside{{"a2"}, 30, 8, 5, 10, 315969629.0};
    beside.lateral = fixed_offset(40.0);
    auto away = drive(graph, beside);
    away.id = "away";
    away.type = data::ObjectType::others;
    scene.tracks = {agent, other, blip, away};
    data::write_argoverse_csv(scene, tracks_path);
  }

  ScratchDir dir;
  std::filesystem::path map_path = dir / "pruned_argoverse_PIT_1_vector_map.xml";
  std::filesystem::path tracks_path = dir / "scene.csv";
  std::string inputs() const { return "--map '" + map_path.string() + "' --tracks '" + tracks_path.string() + "'"; }
};

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream fs(line);
    for (std::string f; std::getline(fs, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

std::string ordered_actions_of(const std::vector<std::vector<std::string>>& rows, const std::string& track) {
  std::vector<data::Action> per_step;
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i][0] == track) per_step.push_back(data::parse_action(rows[i][7]).value());
  return data::format_sequence(data::ordered_sequence(per_step));
}

TEST_F(CliLabel, FocalTrackGetsItsLaneChange) {
  const auto out = dir / "labels.csv";
  const CliResult r = run_actseq("label " + inputs() + " --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = csv_rows(slurp(out));
  ASSERT_EQ(rows.size(), 82u);  // header + 81 steps of the AGENT only
  EXPECT_EQ(rows[0], (std::vector<std::string>{"TRACK_ID", "TIMESTAMP", "X", "Y", "VX", "VY", "LANE_ID", "ACTION",
                                               "CONFIDENCE"}));
  EXPECT_EQ(ordered_actions_of(rows, "agent"), "c,ll,c");
  EXPECT_EQ(rows[1][1], "315969629");
  EXPECT_EQ(rows[2][1], "315969629.1");
  const double confidence = std::stod(rows[1][8]);
  EXPECT_GT(confidence, 0.5);
  EXPECT_LE(confidence, 1.0);
  EXPECT_FALSE(rows[1][6].empty());  // a lane id
  EXPECT_NE(r.out.find("labelled 1 of 1 track"), std::string::npos) << r.out;
}

TEST_F(CliLabel, AllAgentsWithSummaryAndPlots) {
  const auto out = dir / "labels.csv";
  const auto summary = dir / "summary.jsonl";
  const auto plots = dir / "plots";
  const CliResult r = run_actseq("label " + inputs() + " --agents all --threads 2 --out '" + out.string() +
                                 "' --summary '" + summary.string() + "' --plot '" + plots.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<nlohmann::json> lines;
  std::istringstream in(slurp(summary));
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 3u);  // the 0.5 s blip is not labelled
  EXPECT_EQ(lines[0],
            nlohmann::json::parse(
                R"({"track_id":"agent","labelable":true,"reason":null,"ordered":["c","ll","c"],"steps":81})"));
  EXPECT_EQ(lines[1].at("track_id"), "other");
  EXPECT_EQ(lines[1].at("ordered"), nlohmann::json::parse(R"(["c"])"));
  EXPECT_EQ(lines[2].at("track_id"), "away");
  EXPECT_EQ(lines[2].at("labelable"), false);
  EXPECT_NE(lines[2].at("reason").get<std::string>().find("off the map"), std::string::npos);
  EXPECT_EQ(lines[2].at("ordered"), nlohmann::json::array());

  const auto rows = csv_rows(slurp(out));
  ASSERT_EQ(rows.size(), 1u + 81 + 81 + 51);
  for (const auto& row : rows) {
    if (row[0] == "away") {
      EXPECT_EQ(row[7], "") << "an unlabelable track gets no action";
    }
  }
  EXPECT_NE(r.out.find("not labelable: away: off the map"), std::string::npos) << r.out;

  for (const char* name : {"0000_agent.png", "0001_other.png", "0002_away.png"}) {
    const auto [w, h] = png_size(plots / name);
    EXPECT_GT(w, 300u) << name;
    EXPECT_GT(h, 300u) << name;
  }
}

TEST_F(CliLabel, ConfigFileAndOverridesAndPrintConfig) {
  const auto config = dir / "labeler.json";
  std::ofstream(config) << R"({"lanes": {"use_heading": false}})";
  const CliResult r = run_actseq("label --config '" + config.string() +
                                 "' --set actions.lane_change_profile=cosine "
                                 "--print-config");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("lanes").at("use_heading"), false);
  EXPECT_EQ(j.at("actions").at("lane_change_profile"), "cosine");
  EXPECT_EQ(j.at("lanes").at("neighbour_weight"), 0.3);

  const CliResult labelled = run_actseq("label " + inputs() + " --config '" + config.string() + "' --out '" +
                                        (dir / "labels.csv").string() + "'");
  ASSERT_EQ(labelled.exit_code, 0) << labelled.err;
  EXPECT_EQ(ordered_actions_of(csv_rows(slurp(dir / "labels.csv")), "agent"), "c,ll,c");
}

TEST_F(CliLabel, UsageAndInputErrorsAreOneLineAndWriteNothing) {
  const auto out = dir / "labels.csv";
  CliResult r = run_actseq("label --tracks '" + tracks_path.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("--map is required"), std::string::npos) << r.err;

  r = run_actseq("label " + inputs() + " --set lanes.neighbour_weight=3 --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("lanes.neighbour_weight"), std::string::npos) << r.err;

  r = run_actseq("label --map '" + (dir / "missing.xml").string() + "' --tracks '" + tracks_path.string() +
                 "' --out '" + out.string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.err_lines().size(), 1u) << r.err;

  std::ofstream(dir / "broken.csv") << "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n1.0,a,AGENT,nan,2,PIT\n";
  r = run_actseq("label --map '" + map_path.string() + "' --tracks '" + (dir / "broken.csv").string() + "' --out '" +
                 out.string() + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("broken.csv:2"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// Issue 13: an absurd coordinate used to poison its track's smoothed values with NaN, and a second AGENT track
// was ignored in silence; both are now refused at read time with file:line, and nothing is written.
TEST_F(CliLabel, AbsurdCoordinateAndSecondAgentAreRefusedWithTheirLine) {
  const auto out = dir / "labels.csv";
  const auto summary = dir / "summary.jsonl";
  const std::string header = "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n";
  std::ofstream(dir / "absurd.csv") << header << "1.0,a,AGENT,10,2,PIT\n1.1,a,AGENT,1e308,2,PIT\n"
                                    << "1.2,a,AGENT,12,2,PIT\n";
  std::ofstream(dir / "two_agents.csv") << header << "1.0,a,AGENT,10,2,PIT\n1.0,b,AGENT,10,5,PIT\n";
  for (const auto& [file, message] :
       {std::pair{"absurd.csv", "absurd.csv:3: X value '1e308' is out of range"},
        std::pair{"two_agents.csv", "two_agents.csv:3: a second AGENT track, b (track a is the AGENT since line 2)"}}) {
    for (const char* agents : {"focal", "all"}) {
      const CliResult r =
          run_actseq("label --map '" + map_path.string() + "' --tracks '" + (dir / file).string() + "' --agents " +
                     agents + " --out '" + out.string() + "' --summary '" + summary.string() + "'");
      EXPECT_EQ(r.exit_code, 3) << file << " " << agents;
      EXPECT_EQ(r.err_lines().size(), 1u) << r.err;
      EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
      EXPECT_FALSE(std::filesystem::exists(out));
      EXPECT_FALSE(std::filesystem::exists(summary));
    }
  }
}

// Issue 9: a track that drives 30 m past an Argoverse 2 log map's crop edge (tests/fixtures/labeler_map_cut). By
// default it is not labelable; with --set track.label_on_map_part=true its 105 steps on the map are labelled
// (c, ll, c), the 26 cut steps have empty LANE_ID and ACTION cells, and the summary and the output say where the cut
// is.
TEST(CliLabelMapCut, OnMapPartIsLabelledAndTheCutReported) {
  const ScratchDir dir;
  const std::filesystem::path fixtures = std::filesystem::path(TEST_DATA_DIR) / "labeler_map_cut";
  const std::string inputs = "label --map '" + (fixtures / "log_map_archive_map-cut____TST_city_5.json").string() +
                             "' --tracks '" + (fixtures / "leaves_the_map.csv").string() + "'";
  const auto out = dir / "labels.csv";
  const auto summary = dir / "summary.jsonl";
  const std::string outputs = " --out '" + out.string() + "' --summary '" + summary.string() + "'";

  const CliResult by_default = run_actseq(inputs + outputs);
  ASSERT_EQ(by_default.exit_code, 0) << by_default.err;
  EXPECT_NE(by_default.out.find("labelled 0 of 1 track"), std::string::npos) << by_default.out;
  EXPECT_NE(by_default.out.find("not labelable: leaves_the_map: off the map"), std::string::npos) << by_default.out;
  EXPECT_FALSE(nlohmann::json::parse(slurp(summary)).contains("map_cut"));

  const CliResult cut = run_actseq(inputs + " --set track.label_on_map_part=true" + outputs);
  ASSERT_EQ(cut.exit_code, 0) << cut.err;
  EXPECT_NE(cut.out.find("labelled 1 of 1 track"), std::string::npos) << cut.out;
  EXPECT_NE(cut.out.find("cut at the map's edge: leaves_the_map: labelled the part on the map, steps 0-104 of 131"),
            std::string::npos)
      << cut.out;
  const auto rows = csv_rows(slurp(out));
  ASSERT_EQ(rows.size(), 132u);  // header + 131 steps
  std::vector<data::Action> labelled;
  for (std::size_t step = 0; step < 131; ++step) {
    const std::vector<std::string>& row = rows[step + 1];
    ASSERT_EQ(row.size(), 9u) << "step " << step;
    EXPECT_EQ(row[6].empty(), step >= 105) << "LANE_ID of step " << step;
    EXPECT_EQ(row[7].empty(), step >= 105) << "ACTION of step " << step;
    if (!row[7].empty()) labelled.push_back(data::parse_action(row[7]).value());
  }
  EXPECT_EQ(data::format_sequence(data::ordered_sequence(labelled)), "c,ll,c");
  const nlohmann::json line = nlohmann::json::parse(slurp(summary));
  EXPECT_TRUE(line.at("labelable").get<bool>());
  EXPECT_EQ(line.at("ordered"), nlohmann::json({"c", "ll", "c"}));
  ASSERT_TRUE(line.contains("map_cut")) << line.dump();
  EXPECT_EQ(line["map_cut"].at("first_step"), 0);
  EXPECT_EQ(line["map_cut"].at("end_step"), 105);
  EXPECT_EQ(line["map_cut"].at("cut_at_start"), 0);
  EXPECT_EQ(line["map_cut"].at("cut_at_end"), 26);
}

}  // namespace
}  // namespace actseq::test
