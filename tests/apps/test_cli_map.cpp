#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace actseq::test {

// tests/fixtures/cli/pruned_argoverse_PIT_90001_vector_map.xml: a 4-way intersection rotated by 20 degrees
// around (2540, 1210); two lanes per direction east-west, one north-south, 60 m arms:
//
//              N |
//          ======+======   12 approach lanes/exits (26 lanes in all)
//    W   ===== [box] =====   E      14 connectors in the box: 6 straight, 4 left, 4 right
//          ======+======
//              S |
const std::string kMap = fixture("pruned_argoverse_PIT_90001_vector_map.xml");
// 13 parallel lanes whose left neighbours never name them back, plus one far successor: 12 problems.
const std::string kProblemMap = fixture("pruned_argoverse_MIA_90002_vector_map.xml");
// Lane 20 refers to node 99, which does not exist (line 17).
const std::string kBrokenMap = fixture("pruned_argoverse_PIT_90003_vector_map.xml");

std::size_t count_lines_starting_with(const std::string& text, const std::string& prefix) {
  std::size_t count = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) count += line.rfind(prefix, 0) == 0;
  return count;
}

TEST(CliHelp, EveryCommandExplainsItselfWithAnExample) {
  const CliResult top = run_actseq("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("map"), std::string::npos);
  EXPECT_NE(top.out.find("tracks"), std::string::npos);
  for (const std::string command : {"map info", "map render", "tracks info"}) {
    const CliResult help = run_actseq(command + " --help");
    EXPECT_EQ(help.exit_code, 0) << command;
    EXPECT_NE(help.out.find("Usage:"), std::string::npos) << command;
    EXPECT_NE(help.out.find("Example"), std::string::npos) << command;
    EXPECT_NE(help.out.find("actseq " + command), std::string::npos) << command;  // the example runs this command
  }
}

TEST(CliMapInfo, TextSummary) {
  const CliResult r = run_actseq("map info '" + kMap + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("format:             argoverse1\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("city:               PIT\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lanes:              26\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("intersection lanes: 14 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("turn lanes:         4 left, 4 right, 0 u-turn\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bounding box:       x 2470.55 .. 2609.45, y 1143.62 .. 1276.38"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("validation:         no problems\n"), std::string::npos) << r.out;
}

TEST(CliMapInfo, JsonSummary) {
  const CliResult r = run_actseq("map info --json '" + kMap + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("format"), "argoverse1");
  EXPECT_EQ(j.at("city"), "PIT");
  EXPECT_EQ(j.at("lanes"), 26);
  EXPECT_EQ(j.at("intersection_lanes"), 14);
  EXPECT_EQ(j.at("turn_left"), 4);
  EXPECT_EQ(j.at("turn_right"), 4);
  EXPECT_EQ(j.at("turn_uturn"), 0);
  // 8 arms of 60 m and 6 straight connectors of 20-24 m, plus the curved turns: about 1 km of lanes.
  EXPECT_NEAR(j.at("total_length_m").get<double>(), 995.3, 0.1);
  ASSERT_EQ(j.at("bbox").size(), 4u);
  EXPECT_NEAR(j.at("bbox")[0].get<double>(), 2470.5465, 1e-3);
  EXPECT_NEAR(j.at("bbox")[1].get<double>(), 1143.623, 1e-3);
  EXPECT_NEAR(j.at("bbox")[2].get<double>(), 2609.4535, 1e-3);
  EXPECT_NEAR(j.at("bbox")[3].get<double>(), 1276.377, 1e-3);
  EXPECT_TRUE(j.at("problems").is_array());
  EXPECT_TRUE(j.at("problems").empty());
}

TEST(CliMapInfo, TextListsTheFirstTenProblemsJsonAll) {
  const CliResult text = run_actseq("map info '" + kProblemMap + "'");
  ASSERT_EQ(text.exit_code, 0) << text.err;  // problems are reported, not fatal
  EXPECT_NE(text.out.find("validation:         12 problems (first 10 listed)"), std::string::npos) << text.out;
  EXPECT_EQ(count_lines_starting_with(text.out, "  - "), 10u);
  EXPECT_NE(text.out.find("  - lane 1: left neighbour 2 does not name it as its right neighbour\n"), std::string::npos);

  const CliResult json = run_actseq("map info '" + kProblemMap + "' --json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j.at("city"), "MIA");
  ASSERT_EQ(j.at("problems").size(), 12u);
  const auto problems = j.at("problems").get<std::vector<std::string>>();
  EXPECT_NE(
      std::find(problems.begin(), problems.end(), "lane 11: left neighbour 12 does not name it as its right neighbour"),
      problems.end());
  EXPECT_NE(std::find(problems.begin(), problems.end(), "lane 1: successor 13 starts 10.0 m from its end"),
            problems.end());
}

TEST(CliMapInfo, BrokenMapIsOneLineNamingFileAndLine) {
  for (const std::string flags : {"", " --json"}) {
    const CliResult r = run_actseq("map info '" + kBrokenMap + "'" + flags);
    EXPECT_EQ(r.exit_code, 3);  // InputError
    EXPECT_TRUE(r.out.empty()) << r.out;
    ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("actseq: error: " + kBrokenMap + ":17: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("99"), std::string::npos) << r.err;
  }
}

TEST(CliMapInfo, MissingFileIsAnIoError) {
  const CliResult r = run_actseq("map info /nonexistent/actseq/map.xml");
  EXPECT_EQ(r.exit_code, 6);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0], "actseq: error: cannot open /nonexistent/actseq/map.xml");
}

TEST(CliMapRender, WholeMapFitsTheDefaultSize) {
  const ScratchDir dir;
  const auto png = dir / "map.png";
  const CliResult r = run_actseq("map render '" + kMap + "' --out '" + png.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto [width, height] = png_size(png);
  EXPECT_EQ(width, 2000u);  // the map is slightly wider (138.9 m) than tall (132.8 m)
  EXPECT_GT(height, 1850u);
  EXPECT_LT(height, 2000u);
  EXPECT_NE(r.out.find("26 of 26 lanes in view"), std::string::npos) << r.out;
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), std::filesystem::directory_iterator{}), 1);
}

TEST(CliMapRender, MaxSideAndCropAtAGivenResolution) {
  const ScratchDir dir;
  const CliResult small =
      run_actseq("map render '" + kMap + "' --max-side 600 -o '" + (dir / "small.png").string() + "'");
  ASSERT_EQ(small.exit_code, 0) << small.err;
  EXPECT_EQ(png_size(dir / "small.png").first, 600u);

  // 80 x 60 m at 2 px/m plus the 24 px margins.
  const CliResult crop =
      run_actseq("map render '" + kMap + "' --bbox 2500,1180,2580,1240 --px-per-m 2 --lane-ids -o '" +
                 (dir / "crop.png").string() + "'");
  ASSERT_EQ(crop.exit_code, 0) << crop.err;
  EXPECT_EQ(png_size(dir / "crop.png"), std::make_pair(208u, 168u));
  EXPECT_NE(crop.out.find("208 x 168 px"), std::string::npos) << crop.out;
}

TEST(CliMapRender, BoxWithoutLanesWarnsButDraws) {
  const ScratchDir dir;
  const CliResult r =
      run_actseq("map render '" + kMap + "' --bbox=-100,-100,-50,-50 -o '" + (dir / "empty.png").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: no lane"), std::string::npos) << r.err;
  EXPECT_GT(png_size(dir / "empty.png").first, 0u);
}

TEST(CliMapRender, BadBoxesAreConfigErrorsAndWriteNothing) {
  const ScratchDir dir;
  const auto png = dir / "never.png";
  for (const std::string bbox : {"1,2,3", "1,2,x,4", "5,0,1,1", "0,0,1,1,2", "0,0,nan,1"}) {
    const CliResult r = run_actseq("map render '" + kMap + "' --bbox=" + bbox + " -o '" + png.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << bbox;  // ConfigError
    ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("actseq: error: --bbox '" + bbox + "': ", 0), 0u) << r.err;
  }
  const CliResult huge = run_actseq("map render '" + kMap + "' --px-per-m 1000 -o '" + png.string() + "'");
  EXPECT_EQ(huge.exit_code, 2);
  EXPECT_NE(huge.err.find("more than the limit"), std::string::npos) << huge.err;
  EXPECT_FALSE(std::filesystem::exists(png));
}

TEST(CliMapRender, NeedsAnOutputAndAReadableMap) {
  const CliResult no_out = run_actseq("map render '" + kMap + "'");
  EXPECT_NE(no_out.exit_code, 0);
  EXPECT_NE(no_out.err.find("--out"), std::string::npos) << no_out.err;
  const ScratchDir dir;
  const CliResult broken = run_actseq("map render '" + kBrokenMap + "' -o '" + (dir / "x.png").string() + "'");
  EXPECT_EQ(broken.exit_code, 3);
  EXPECT_EQ(broken.err_lines().size(), 1u) << broken.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

}  // namespace actseq::test
