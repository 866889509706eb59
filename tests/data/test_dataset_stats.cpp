// Dataset statistics (the paper's Table I) and the golden regression check.
#include <gtest/gtest.h>

#include "actseq/core/error.hpp"
#include "actseq/data/dataset_stats.hpp"
#include "test_dataset_samples.hpp"

namespace actseq::data {
namespace {

using test::build_small_dataset;
using test::small_units;
using test::TempDir;

const std::filesystem::path kGolden = std::filesystem::path(TEST_DATA_DIR) / "dataset/golden_small.json";

TEST(DatasetStatsTest, CountsFutureStepsPerActionAndWindowsPerReason) {
  TempDir dir{"stats_counts"};
  build_small_dataset(dir.path());
  const DatasetStats stats = compute_stats(DatasetReader(dir.path()));
  ASSERT_EQ(stats.splits.size(), 2u);
  const SplitStats& train = stats.splits[0];
  EXPECT_EQ(train.split, "train");
  EXPECT_EQ(train.samples, 7u);
  // Future steps of train: tl 15 + 20, ll 10, lr 8, the rest cruise (7 x 30 = 210).
  EXPECT_EQ(train.future_steps, (std::array<std::uint64_t, 5>{157, 35, 0, 10, 8}));
  EXPECT_EQ(train.windows(), 11u);
  EXPECT_NEAR(train.labelable_fraction(), 7.0 / 11.0, 1e-12);
  EXPECT_NEAR(train.share(Action::turn_left), 35.0 / 210.0, 1e-12);
  const SplitStats& val = stats.splits[1];
  EXPECT_EQ(val.future_steps, (std::array<std::uint64_t, 5>{30, 0, 30, 0, 0}));
  EXPECT_EQ(stats.content_hash, DatasetReader(dir.path()).manifest().content_hash);
}

TEST(DatasetStatsTest, MarkdownAndCsvShowTableOne) {
  TempDir dir{"stats_tables"};
  build_small_dataset(dir.path());
  const DatasetStats stats = compute_stats(DatasetReader(dir.path()));
  const std::string markdown = format_stats_markdown(stats);
  EXPECT_NE(markdown.find("| Split | Total | Cruise | Turn left | Turn right | Change left | Change right |"),
            std::string::npos);
  EXPECT_NE(markdown.find("| train | 7 | 74.8% | 16.7% | 0.0% | 4.8% | 3.8% |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| val | 2 | 50.0% | 0.0% | 50.0% | 0.0% | 0.0% |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| train | 11 | 7 | 63.6% |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| train | unconnected lane transition | 2 | 18.2% |"), std::string::npos) << markdown;

  EXPECT_EQ(format_label_csv(stats),
            "split,samples,future_steps,c_percent,tl_percent,tr_percent,ll_percent,lr_percent\n"
            "train,7,210,74.762,16.667,0.000,4.762,3.810\n"
            "val,2,60,50.000,0.000,50.000,0.000,0.000\n");
  EXPECT_EQ(format_windows_csv(stats),
            "split,outcome,windows,percent_of_windows\n"
            "train,labelable,7,63.636\n"
            "train,gap over 0.3 s in the target track,1,9.091\n"
            "train,off map,1,9.091\n"
            "train,unconnected lane transition,2,18.182\n"
            "val,labelable,2,66.667\n"
            "val,gap over 0.3 s in the target track,1,33.333\n");
  write_stats(stats, dir / "stats");
  EXPECT_EQ(read_file(dir / "stats/label_distribution.md"), markdown);
  EXPECT_TRUE(std::filesystem::exists(dir / "stats/windows.csv"));
}

TEST(Golden, SmallDatasetMatchesItsFixture) {
  TempDir dir{"golden_pass"};
  build_small_dataset(dir.path());
  const DatasetStats stats = compute_stats(DatasetReader(dir.path()));
  EXPECT_EQ(golden_differences(read_golden(kGolden), stats), std::vector<std::string>{})
      << "if the sample encoding changed on purpose, regenerate with: actseq dataset check OUT --golden " << kGolden
      << " --write\n"
      << format_golden(stats);
  EXPECT_EQ(parse_golden(format_golden(stats), "roundtrip"), stats);
}

TEST(Golden, OneChangedLabelIsExplained) {
  TempDir dir{"golden_fail"};
  auto units = small_units();
  units[2].samples[1].future_labels[29] = Action::change_left;  // train: one cruise step becomes ll
  build_small_dataset(dir.path(), units);
  const std::vector<std::string> differences =
      golden_differences(read_golden(kGolden), compute_stats(DatasetReader(dir.path())));
  ASSERT_EQ(differences.size(), 4u) << ::testing::PrintToString(differences);
  EXPECT_EQ(differences[0],
            "train: share of c 74.76% expected, 74.29% actual (157 of 210 future steps expected, 156 of 210 actual)");
  EXPECT_EQ(differences[1],
            "train: share of ll 4.76% expected, 5.24% actual (10 of 210 future steps expected, 11 of 210 actual)");
  EXPECT_NE(differences[2].find("train: hash of the samples"), std::string::npos);
  EXPECT_NE(differences[3].find("content hash"), std::string::npos);
}

TEST(Golden, ChangedSampleWithTheSameCountsShowsInTheHash) {
  TempDir dir{"golden_hash"};
  auto units = small_units();
  units[1].samples[0].future_positions[3].x_m += 0.5f;
  build_small_dataset(dir.path(), units);
  const std::vector<std::string> differences =
      golden_differences(read_golden(kGolden), compute_stats(DatasetReader(dir.path())));
  ASSERT_EQ(differences.size(), 2u);
  EXPECT_EQ(differences[0].rfind("val: hash of the samples", 0), 0u) << differences[0];
}

TEST(Golden, MissingSplitAndExclusionsAreExplained) {
  DatasetStats expected;
  expected.splits.push_back({"train", 5, {150, 0, 0, 0, 0}, {{"off map", 2}}, 1});
  expected.splits.push_back({"val", 1, {30, 0, 0, 0, 0}, {}, 2});
  DatasetStats actual;
  actual.splits.push_back({"train", 5, {150, 0, 0, 0, 0}, {{"off map", 3}}, 1});
  const std::vector<std::string> differences = golden_differences(expected, actual);
  EXPECT_EQ(differences, (std::vector<std::string>{"split 'val': in the golden file, not in the dataset",
                                                   "train: windows excluded for 'off map': 2 expected, 3 actual"}));
}

TEST(Golden, MalformedFileNamesItself) {
  try {
    parse_golden("{\"format\": \"actseq-dataset-golden\", \"version\": 1}", "golden.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("golden.json: ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace actseq::data
