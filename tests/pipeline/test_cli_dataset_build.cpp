// actseq dataset build through the built binary: the golden check on the committed SUMO export in Argoverse layout
// (tests/fixtures/dataset_sumo_argoverse, see its README.md, built in every build), --tracks, and usage errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_runner.hpp"

namespace actseq::test {
namespace {

const std::string kFixture = std::string(TEST_DATA_DIR) + "/dataset_sumo_argoverse";

TEST(CliDatasetBuild, SumoExportInArgoverseLayoutMatchesItsGoldenFile) {
  const ScratchDir dir;
  const std::string out = (dir / "dataset").string();
  const CliResult build = run_actseq("dataset build --argoverse '" + kFixture + "' --maps '" + kFixture +
                                     "/map_files' --out '" + out + "' --chunk 16 --quiet");
  ASSERT_EQ(build.exit_code, 0) << build.err;
  EXPECT_NE(build.out.find("| train |"), std::string::npos) << build.out;  // Table I is printed
  EXPECT_NE(build.err.find("test_obs files not used"), std::string::npos) << build.err;
  const CliResult check = run_actseq("dataset check '" + out + "' --golden '" + kFixture + "/golden.json'");
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err
                                << "\nIf the labeler or the sample format changed on purpose, regenerate golden.json "
                                   "as tests/fixtures/dataset_sumo_argoverse/README.md says, and review its diff.";
  EXPECT_NE(check.out.find("matches"), std::string::npos) << check.out;
}

TEST(CliDatasetBuild, NeedsExactlyOneSource) {
  const ScratchDir dir;
  const CliResult none = run_actseq("dataset build --out '" + (dir / "x").string() + "'");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("give exactly one source"), std::string::npos) << none.err;
  const CliResult no_maps =
      run_actseq("dataset build --argoverse '" + kFixture + "' --out '" + (dir / "x").string() + "'");
  EXPECT_EQ(no_maps.exit_code, 2);
  EXPECT_NE(no_maps.err.find("--maps"), std::string::npos) << no_maps.err;
  // The split options of --tracks would be ignored by --argoverse (it keeps its folders' split): refused by name.
  for (const std::string option : {"--split 1,1,1", "--one-split test"}) {
    const CliResult tracks_only = run_actseq("dataset build --argoverse '" + kFixture + "' --maps '" + kFixture +
                                             "/map_files' " + option + " --out '" + (dir / "x").string() + "'");
    EXPECT_EQ(tracks_only.exit_code, 2) << option;
    const std::string name = option.substr(0, option.find(' '));
    EXPECT_NE(tracks_only.err.find(name + " is for --tracks"), std::string::npos) << tracks_only.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "x")) << option;
  }
#ifdef ACTSEQ_TEST_HAVE_SUMO
  const CliResult no_samples = run_actseq("dataset build --sumo --scenario '" + std::string(ACTSEQ_SCENARIO_DIR) +
                                          "/intersection4.json' --out '" + (dir / "x").string() + "'");
  EXPECT_EQ(no_samples.exit_code, 2);
  EXPECT_NE(no_samples.err.find("--samples"), std::string::npos) << no_samples.err;
#endif
}

// --tracks through the binary: a malformed row is exit code 3 naming file and line, and leaves no folder; a good file
// on a map from a folder prints Table I and says how the map was read.
TEST(CliDatasetBuild, TracksBuildNamesABadRowAndSaysHowTheMapWasRead) {
  const ScratchDir dir;
  const std::string cli = std::string(TEST_DATA_DIR) + "/cli";
  const std::string out = (dir / "dataset").string();
  const CliResult bad = run_actseq("dataset build --tracks '" + cli + "/broken_scene_PIT.csv' --map '" + cli +
                                   "/pruned_argoverse_PIT_90001_vector_map.xml' --out '" + out + "' --quiet");
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_NE(bad.err.find("broken_scene_PIT.csv:6:"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(out));

  const CliResult no_map = run_actseq("dataset build --tracks '" + cli + "/scene_PIT.csv' --out '" + out + "'");
  EXPECT_EQ(no_map.exit_code, 2);
  EXPECT_NE(no_map.err.find("--map"), std::string::npos) << no_map.err;
  const CliResult argoverse_maps = run_actseq("dataset build --tracks '" + cli + "/scene_PIT.csv' --maps '" + cli +
                                              "' --map '" + cli + "' --out '" + out + "'");
  EXPECT_EQ(argoverse_maps.exit_code, 2);
  EXPECT_NE(argoverse_maps.err.find("--maps is for --argoverse"), std::string::npos) << argoverse_maps.err;

  const CliResult good = run_actseq("dataset build --tracks '" + cli + "/scene_PIT.csv' --map '" + cli +
                                    "/pruned_argoverse_PIT_90001_vector_map.xml' --agents focal --one-split test "
                                    "--out '" +
                                    out + "' --quiet");
  ASSERT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("| test |"), std::string::npos) << good.out;  // Table I
  EXPECT_NE(good.err.find("map pruned_argoverse_PIT_90001_vector_map.xml read as argoverse1"), std::string::npos)
      << good.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "dataset" / "stats"));
}

#ifndef ACTSEQ_TEST_HAVE_SUMO
// A build without the SUMO harness still has dataset build; --sumo names the reason before any other complaint.
TEST(CliDatasetBuild, SumoSourceSaysThisBuildHasNoSumoHarness) {
  const ScratchDir dir;
  const CliResult r = run_actseq("dataset build --sumo --scenario '" + std::string(ACTSEQ_SCENARIO_DIR) +
                                 "/intersection4.json' --samples 10 --out '" + (dir / "x").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("built without the SUMO harness"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x"));
}
#endif

}  // namespace
}  // namespace actseq::test
