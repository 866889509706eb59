#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace actseq::test {

// tests/fixtures/cli/scene_PIT.csv, on the map of test_cli_map.cpp, 10 Hz from t = 315969629.019691:
//   AV     (...0000)  50 samples, 4.9 s, straight west
//   AGENT  (...31007) 50 samples, 4.9 s, turning left
//   OTHERS (...31008) 17 samples over 1.9 s: steps 10..29 without 21..23, one 0.4 s gap
const std::string kScene = fixture("scene_PIT.csv");
// The same scene cut after 11 rows, with X = "25x1.5" on line 6.
const std::string kBrokenScene = fixture("broken_scene_PIT.csv");

TEST(CliTracksInfo, TextSummary) {
  const CliResult r = run_actseq("tracks info '" + kScene + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("city:          PIT\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tracks:        3 (AGENT 1, AV 1, OTHERS 1)\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("samples:       117\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("scene span:    4.900 s (315969629.019691 .. 315969633.919691)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("durations:     min 1.90 s, mean 3.90 s, max 4.90 s\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("median step 0.100 s (10.0 Hz)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gaps:          1 step over 0.150 s; largest 0.400 s on track "
                       "00000000-0000-0000-0000-000000031008 after t = 315969631.019691"),
            std::string::npos)
      << r.out;
}

TEST(CliTracksInfo, JsonSummary) {
  const CliResult r = run_actseq("tracks info --json '" + kScene + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("tracks"), 3);
  EXPECT_EQ(j.at("city"), "PIT");
  EXPECT_EQ(j.at("object_types").at("AGENT"), 1);
  EXPECT_EQ(j.at("object_types").at("OTHERS"), 1);
  EXPECT_EQ(j.at("focal_track"), "00000000-0000-0000-0000-000000031007");
  EXPECT_DOUBLE_EQ(j.at("duration_s").at("min").get<double>(), 1.9);
  EXPECT_DOUBLE_EQ(j.at("duration_s").at("max").get<double>(), 4.9);
  EXPECT_DOUBLE_EQ(j.at("scene_span_s").get<double>(), 4.9);
  EXPECT_DOUBLE_EQ(j.at("median_dt_s").get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j.at("sampling_hz").get<double>(), 10.0);
  EXPECT_EQ(j.at("first_timestamp").get<double>(), 315969629.019691);  // microseconds kept
  EXPECT_EQ(j.at("gaps").at("count"), 1);
  EXPECT_DOUBLE_EQ(j.at("gaps").at("largest_s").get<double>(), 0.4);
  EXPECT_EQ(j.at("gaps").at("largest_track"), "00000000-0000-0000-0000-000000031008");
}

TEST(CliTracksInfo, BrokenRowIsOneLineNamingFileAndLine) {
  const CliResult r = run_actseq("tracks info '" + kBrokenScene + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(r.out.empty()) << r.out;  // no partial summary
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0], "actseq: error: " + kBrokenScene + ":6: bad X value '25x1.5' (need a finite number)");
}

TEST(CliTracksInfo, EmptyAndMissingFiles) {
  const ScratchDir dir;
  const auto empty = dir / "empty.csv";
  std::ofstream(empty).close();
  const CliResult r = run_actseq("tracks info '" + empty.string() + "'");
  EXPECT_EQ(r.exit_code, 3);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("actseq: error: " + empty.string() + ": empty file", 0), 0u) << r.err;

  const CliResult missing = run_actseq("tracks info /nonexistent/actseq/scene.csv");
  EXPECT_EQ(missing.exit_code, 6);
  EXPECT_EQ(missing.err_lines().size(), 1u) << missing.err;

  const CliResult no_argument = run_actseq("tracks info");
  EXPECT_NE(no_argument.exit_code, 0);
  EXPECT_NE(no_argument.err.find("CSV"), std::string::npos) << no_argument.err;
}

}  // namespace actseq::test
