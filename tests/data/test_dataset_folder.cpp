// The dataset folder: build, random access, split separation, resume after a kill, refused inputs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"
#include "test_dataset_samples.hpp"

namespace actseq::data {
namespace {

using test::build_small_dataset;
using test::folder_contents;
using test::small_build_options;
using test::small_units;
using test::TempDir;

using test::error_of;

std::vector<std::uint32_t> numbers(const std::vector<BuildUnit>& units) {
  std::vector<std::uint32_t> out;
  for (BuildUnit u : units) out.push_back(u.value());
  return out;
}

TEST(DatasetFolder, ReaderGivesEverySampleOfEachSplitInUnitOrder) {
  TempDir dir{"dataset_read"};
  const auto units = small_units();
  const Manifest manifest = build_small_dataset(dir.path(), units);

  const DatasetReader reader(dir.path());
  EXPECT_EQ(reader.splits(), (std::vector<std::string>{"train", "val"}));
  ASSERT_EQ(reader.size("train"), 7u);
  ASSERT_EQ(reader.size("val"), 2u);
  // train = units 0, 2, 3 in that order; random access in any order.
  EXPECT_EQ(reader.get("train", 6), units[3].samples[1]);
  EXPECT_EQ(reader.get("train", 3), units[2].samples[0]);
  EXPECT_EQ(reader.get("val", 1), units[1].samples[1]);
  EXPECT_EQ(reader.get("train", 0), units[0].samples[0]);

  std::vector<std::string> streamed;
  reader.for_each("train", [&](const Sample& s) { streamed.push_back(sample_id(s)); });
  ASSERT_EQ(streamed.size(), 7u);
  EXPECT_EQ(streamed.front(), "scene-000/veh-0@100.000");
  EXPECT_EQ(streamed.back(), "scene-004/veh-8@108.000");

  EXPECT_EQ(reader.map_path("TEST.xml"), dir / "maps/TEST.xml");
  EXPECT_EQ(read_file(reader.map_path("TEST.xml")), test::kSmallMap);
  EXPECT_EQ(manifest.find_split("val")->excluded, (WindowCounts{{"gap over 0.3 s in the target track", 1}}));
  EXPECT_EQ(
      manifest.find_split("train")->excluded,
      (WindowCounts{{"gap over 0.3 s in the target track", 1}, {"off map", 1}, {"unconnected lane transition", 2}}));
  EXPECT_NO_THROW(reader.verify());
}

TEST(DatasetFolder, SamplingWeightsFollowThePaper) {
  TempDir dir{"dataset_weights"};
  build_small_dataset(dir.path());
  const DatasetReader reader(dir.path());
  // train: cruise, turn, lane change | lane change, cruise | turn, cruise
  EXPECT_EQ(reader.sampling_weights("train"), (std::vector<double>{1, 3, 10, 10, 1, 3, 1}));
  EXPECT_EQ(reader.weight_class("val", 0), WeightClass::turn);
}

TEST(DatasetFolder, UnknownSplitNamesTheKnownOnes) {
  TempDir dir{"dataset_split_name"};
  build_small_dataset(dir.path());
  const DatasetReader reader(dir.path());
  EXPECT_NE(error_of([&] { reader.size("test"); }).find("no split 'test' (it has: train, val)"), std::string::npos);
  EXPECT_THROW(reader.get("val", 2), ConfigError);
}

TEST(SplitSeparation, EachSplitHoldsOnlyItsOwnUnitsScenes) {
  TempDir dir{"dataset_separation"};
  build_small_dataset(dir.path());
  const DatasetReader reader(dir.path());
  std::set<std::string> train_scenes, val_scenes;
  reader.for_each("train", [&](const Sample& s) { train_scenes.insert(s.scene); });
  reader.for_each("val", [&](const Sample& s) { val_scenes.insert(s.scene); });
  EXPECT_EQ(val_scenes, (std::set<std::string>{"scene-100", "scene-101"}));
  for (const std::string& scene : val_scenes) EXPECT_FALSE(train_scenes.contains(scene));
}

TEST(SplitSeparation, SceneInTwoSplitsIsRefused) {
  TempDir dir{"dataset_leak"};
  auto units = small_units();
  units[1].samples[0].scene = "scene-001";  // a train scene slips into val
  EXPECT_NE(error_of([&] {
              build_small_dataset(dir.path(), units);
            }).find("scene 'scene-001' has samples in splits 'train' and 'val': splits must not share scenes"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "manifest.json"));
}

TEST(SplitSeparation, UnitCannotMoveToAnotherSplit) {
  TempDir dir{"dataset_unit_split"};
  DatasetWriter writer(dir.path(), small_build_options());
  writer.write_unit(BuildUnit{0}, "train", small_units()[0].samples);
  EXPECT_THROW(writer.begin_unit(BuildUnit{0}, "val"), ConfigError);
}

// A build killed in the middle of unit 2 (a real SIGKILL: the temp file of the shard it was writing stays),
// then resumed by a new writer, gives the same folder byte for byte as a build that ran through.
TEST(Resume, KilledBuildResumesToTheIdenticalDataset) {
  TempDir dir{"dataset_resume"};
  const auto units = small_units();
  build_small_dataset(dir / "uninterrupted", units);

  const std::filesystem::path out = dir / "resumed";
  const pid_t child = ::fork();
  ASSERT_NE(child, -1);
  if (child == 0) {
    DatasetWriter writer(out, small_build_options());
    writer.add_map("TEST.xml", test::kSmallMap);
    test::write_small_unit(writer, 0, units);
    test::write_small_unit(writer, 1, units);
    UnitWriter unit2 = writer.begin_unit(BuildUnit{2}, "train");
    unit2.add(units[2].samples[0]);
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));

  std::size_t temp_files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(out))
    temp_files += entry.path().filename().string().find(".tmp.") != std::string::npos;
  ASSERT_EQ(temp_files, 1u) << "the killed writer leaves its half shard behind";
  EXPECT_FALSE(std::filesystem::exists(out / "train/shard-000002.bin"));

  DatasetWriter resumed(out, small_build_options());
  EXPECT_EQ(numbers(resumed.missing_units()), (std::vector<std::uint32_t>{2, 3}));
  resumed.add_map("TEST.xml", test::kSmallMap);
  for (std::uint32_t u = 0; u < 4; ++u)
    if (!resumed.has_unit(BuildUnit{u})) test::write_small_unit(resumed, u, units);
  resumed.finalize();

  EXPECT_EQ(folder_contents(out), folder_contents(dir / "uninterrupted"));
}

TEST(Resume, AnyUnitOrderGivesTheIdenticalDataset) {
  TempDir dir{"dataset_order"};
  const auto units = small_units();
  build_small_dataset(dir / "in_order", units);
  DatasetWriter writer(dir / "reversed", small_build_options());
  for (std::size_t u = units.size(); u-- > 0;) test::write_small_unit(writer, u, units);
  writer.add_map("TEST.xml", test::kSmallMap);
  writer.finalize();
  EXPECT_EQ(folder_contents(dir / "reversed"), folder_contents(dir / "in_order"));
}

TEST(Resume, CorruptedShardIsDiscardedAndRebuilt) {
  TempDir dir{"dataset_rebuild"};
  const auto units = small_units();
  build_small_dataset(dir.path(), units);
  const auto before = folder_contents(dir.path());
  std::filesystem::resize_file(dir / "val/shard-000001.bin", 40);

  DatasetWriter writer(dir.path(), small_build_options());
  EXPECT_FALSE(writer.has_unit(BuildUnit{1}));
  ASSERT_EQ(writer.discarded_shards().size(), 1u);
  EXPECT_NE(writer.discarded_shards()[0].find("shard-000001.bin: bad checksum"), std::string::npos);
  test::write_small_unit(writer, 1, units);
  writer.finalize();
  EXPECT_EQ(folder_contents(dir.path()), before);
}

TEST(Resume, OtherBuildOptionsAreRefused) {
  TempDir dir{"dataset_options"};
  { DatasetWriter writer(dir.path(), small_build_options()); }
  DatasetBuildOptions other = small_build_options();
  other.parameters["seed"] = "8";
  const std::string message = error_of([&] { DatasetWriter writer(dir.path(), other); });
  EXPECT_NE(message.find("/build/parameters/seed was \"7\", now \"8\""), std::string::npos) << message;
}

TEST(Finalize, IncompleteBuildListsTheMissingUnits) {
  TempDir dir{"dataset_incomplete"};
  DatasetWriter writer(dir.path(), small_build_options());
  writer.add_map("TEST.xml", test::kSmallMap);
  test::write_small_unit(writer, 1, small_units());
  EXPECT_NE(error_of([&] { writer.finalize(); }).find("build incomplete: 3 of 4 units missing (units 0, 2, 3)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { DatasetReader reader(dir.path()); }).find("was not finalized"), std::string::npos);
}

TEST(Finalize, SampleOfAMapNotStoredIsRefused) {
  TempDir dir{"dataset_nomap"};
  DatasetWriter writer(dir.path(), small_build_options());
  const auto units = small_units();
  for (std::size_t u = 0; u < units.size(); ++u) test::write_small_unit(writer, u, units);
  EXPECT_NE(error_of([&] { writer.finalize(); }).find("refers to map 'TEST.xml', which is not stored"),
            std::string::npos);
}

TEST(Finalize, MapKeyCannotChangeContents) {
  TempDir dir{"dataset_map_change"};
  DatasetWriter writer(dir.path(), small_build_options());
  writer.add_map("TEST.xml", "one");
  writer.add_map("TEST.xml", "one");
  EXPECT_THROW(writer.add_map("TEST.xml", "two"), InputError);
}

TEST(Writer, InvalidSampleIsRefusedWithItsId) {
  TempDir dir{"dataset_invalid"};
  DatasetWriter writer(dir.path(), small_build_options());
  auto samples = small_units()[0].samples;
  samples[1].future_positions.clear();
  EXPECT_NE(error_of([&] {
              writer.write_unit(BuildUnit{0}, "train", samples);
            }).find("sample scene-000/veh-1@101.000: 0 future positions, expected 30"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "train/shard-000000.bin"));
  EXPECT_THROW(writer.begin_unit(BuildUnit{4}, "train"), ConfigError);
  EXPECT_THROW(writer.begin_unit(BuildUnit{0}, "Train"), ConfigError);
}

TEST(Reader, CorruptedRecordIsRefusedOnRandomAccessAndByVerify) {
  TempDir dir{"dataset_corrupt"};
  build_small_dataset(dir.path());
  {
    std::fstream file(dir / "train/shard-000002.bin", std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(70);
    file.put('\x55');
  }
  const DatasetReader reader(dir.path());  // opening reads only the manifest and index
  EXPECT_NE(error_of([&] { reader.get("train", 3); }).find("bad checksum of the record"), std::string::npos);
  EXPECT_NO_THROW(reader.get("train", 0));
  EXPECT_NE(error_of([&] { reader.verify(); }).find("shard-000002.bin: bad checksum"), std::string::npos);
}

TEST(Reader, WrongDatasetVersionIsRefused) {
  TempDir dir{"dataset_version"};
  build_small_dataset(dir.path());
  std::string manifest = read_file(dir / "manifest.json");
  const std::size_t at = manifest.find("\"version\": 1");
  ASSERT_NE(at, std::string::npos);
  manifest.replace(at, 12, "\"version\": 3");
  write_file_atomically(dir / "manifest.json", manifest);
  EXPECT_NE(
      error_of([&] { DatasetReader reader(dir.path()); }).find("manifest.json: dataset format version 3, expected 1"),
      std::string::npos);
}

TEST(Reader, MissingShardIsNamedOnOpen) {
  TempDir dir{"dataset_missing_shard"};
  build_small_dataset(dir.path());
  std::filesystem::remove(dir / "val/shard-000001.bin");
  EXPECT_NE(error_of([&] { DatasetReader reader(dir.path()); }).find("shard val/shard-000001.bin is missing"),
            std::string::npos);
}

}  // namespace
}  // namespace actseq::data
