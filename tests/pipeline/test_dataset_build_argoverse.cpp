// The Argoverse-layout build on a small synthetic folder (dataset_build_fixtures.hpp): what becomes a sample, what
// is counted as excluded and why, determinism over threads, resume after an interruption, refused inputs.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/data/dataset_stats.hpp"
#include "actseq/pipeline/dataset_build_argoverse.hpp"
#include "dataset_build_fixtures.hpp"

namespace actseq::pipeline {
namespace {

namespace fs = std::filesystem;
using data::Action;

class ArgoverseBuildTest : public ::testing::Test {
 protected:
  void SetUp() override { maps = test::write_argoverse_folder(root); }

  ArgoverseBuildOptions options(const std::string& out_name, unsigned threads = 2) {
    ArgoverseBuildOptions o;
    o.root = root;
    o.maps_dir = maps;
    o.out = root / out_name;
    o.files_per_unit = 2;
    o.threads = threads;
    return o;
  }

  test::ScratchDir scratch{"av1-input"};
  fs::path root = scratch.path();
  fs::path maps;
};

TEST_F(ArgoverseBuildTest, LabelsTheFocalAgentOfEveryFileAndCountsTheRest) {
  const ArgoverseBuildReport report = build_argoverse_dataset(options("out"));
  EXPECT_EQ(report.units, 4u + 2u);  // train: 7 files in chunks of 2, val: 3 files
  EXPECT_EQ(report.test_obs_files, 2u);
  ASSERT_EQ(report.file_errors.size(), 1u);
  EXPECT_NE(report.file_errors[0].find("6.csv"), std::string::npos);

  const data::DatasetReader dataset(root / "out");
  EXPECT_EQ(dataset.splits(), (std::vector<std::string>{"train", "val"}));
  EXPECT_EQ(dataset.size("train"), 5u);
  EXPECT_EQ(dataset.size("val"), 3u);
  const data::SplitEntry& train = *dataset.manifest().find_split("train");
  EXPECT_EQ(train.excluded, (data::WindowCounts{{"off the map", 1}, {"unreadable CSV file", 1}}));

  std::set<std::string> changing;
  dataset.for_each("train", [&](const data::Sample& s) {
    EXPECT_EQ(s.target_id, "agent");
    EXPECT_EQ(s.map_key, "pruned_argoverse_TST_1_vector_map.xml");
    EXPECT_FALSE(s.truth_labels);
    if (std::find(s.future_labels.begin(), s.future_labels.end(), Action::change_left) != s.future_labels.end())
      changing.insert(s.scene);
  });
  EXPECT_EQ(changing, (std::set<std::string>{"train/data/2.csv", "train/data/4.csv"}));
  EXPECT_NO_THROW(dataset.map_path("pruned_argoverse_TST_1_vector_map.xml"));
}

TEST_F(ArgoverseBuildTest, AllAgentsLabelsEveryTrackThatCoversTheWindow) {
  ArgoverseBuildOptions o = options("out-all");
  o.agents = labeler::AgentSelection::all;
  build_argoverse_dataset(o);
  const data::DatasetReader dataset(root / "out-all");
  // 5 readable train files x (agent, ahead) + file 7's "ahead"; every "far" and file 7's agent are off the map.
  EXPECT_EQ(dataset.size("train"), 5u * 2u + 1u);
  EXPECT_EQ(dataset.manifest().find_split("train")->excluded.at("off the map"), 6u + 1u);
}

TEST_F(ArgoverseBuildTest, SameBytesForAnyThreadCount) {
  build_argoverse_dataset(options("one", 1));
  build_argoverse_dataset(options("two", 2));
  EXPECT_EQ(test::folder_contents(root / "one"), test::folder_contents(root / "two"));
}

TEST_F(ArgoverseBuildTest, ResumeAfterAnInterruptionGivesTheSameDataset) {
  build_argoverse_dataset(options("clean"));
  struct Interrupt {};
  EXPECT_THROW(build_argoverse_dataset(options("resumed", 1),
                                       [](const BuildProgress& p) {
                                         if (p.stage == "label" && p.done == 5) throw Interrupt{};
                                       }),
               Interrupt);
  EXPECT_FALSE(fs::exists(root / "resumed" / "manifest.json"));
  const ArgoverseBuildReport resumed = build_argoverse_dataset(options("resumed"));
  EXPECT_EQ(resumed.units_built, 4u);  // two units were finished before the interruption
  EXPECT_EQ(test::folder_contents(root / "clean"), test::folder_contents(root / "resumed"));
}

TEST_F(ArgoverseBuildTest, RefusesAResumeWithOtherOptions) {
  build_argoverse_dataset(options("out"));
  ArgoverseBuildOptions other = options("out");
  other.sample.neighbour_radius_m = 80;
  try {
    build_argoverse_dataset(other);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("neighbour_radius_m"), std::string::npos) << e.what();
  }
}

TEST_F(ArgoverseBuildTest, ACityWithoutAMapIsAnErrorNamingTheFile) {
  data::Scene elsewhere = test::corridor_scene(10, false, "MIA");
  data::write_argoverse_csv(elsewhere, root / "val" / "data" / "9.csv");
  try {
    build_argoverse_dataset(options("out"));
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("9.csv: CITY_NAME 'MIA' has no map"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("maps for: TST"), std::string::npos) << e.what();
  }
}

TEST_F(ArgoverseBuildTest, AFolderWithoutArgoverseFilesIsAnError) {
  ArgoverseBuildOptions o = options("out");
  o.root = maps;
  EXPECT_THROW(build_argoverse_dataset(o), ConfigError);
}

TEST(ArgoverseFileOrder, NumericNamesSortByValue) {
  const test::ScratchDir dir("order");
  for (const char* name : {"10.csv", "2.csv", "1.csv", "b.csv", "a.csv", "notes.txt"}) std::ofstream(dir / name) << "x";
  std::vector<std::string> names;
  for (const fs::path& p : list_argoverse_files(dir)) names.push_back(p.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"1.csv", "2.csv", "10.csv", "a.csv", "b.csv"}));
}

}  // namespace
}  // namespace actseq::pipeline
