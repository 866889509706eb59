// Samples and shard files: encoding round trip, validation, weight classes, checksum and version checks.
#include <gtest/gtest.h>

#include <fstream>

#include "actseq/core/error.hpp"
#include "actseq/data/shard.hpp"
#include "test_dataset_samples.hpp"

namespace actseq::data {
namespace {

using test::labels_with;
using test::synthetic_sample;
using test::TempDir;

using test::error_of;

void overwrite_byte(const std::filesystem::path& path, std::uint64_t offset, char value) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp(static_cast<std::streamoff>(offset));
  file.put(value);
}

TEST(SampleEncoding, RoundTripsEveryField) {
  Sample sample = synthetic_sample("scene-7", 7, labels_with(Action::change_right, 4, 9));
  sample.truth_labels = labels_with(Action::change_right, 5, 8);
  const std::string bytes = encode_sample(sample);
  EXPECT_EQ(decode_sample(bytes, "test"), sample);
  EXPECT_EQ(encode_sample(decode_sample(bytes, "test")), bytes);
}

TEST(SampleEncoding, TruncatedOrPaddedBytesAreRejected) {
  const std::string bytes = encode_sample(synthetic_sample("scene", 1, labels_with(Action::cruise, 0, 0)));
  EXPECT_NE(error_of([&] { decode_sample(bytes.substr(0, bytes.size() - 3), "rec"); }).find("rec: truncated"),
            std::string::npos);
  EXPECT_NE(error_of([&] { decode_sample(bytes + "x", "rec"); }).find("unexpected bytes"), std::string::npos);
}

TEST(SampleValidation, ReportsEveryProblem) {
  Sample sample = synthetic_sample("scene", 1, labels_with(Action::cruise, 0, 0));
  sample.future_labels.pop_back();
  sample.agents[1].observed[3].reset();  // the target
  const std::vector<std::string> problems = sample_problems(sample, 20, 30);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0], "target absent at observed step 3");
  EXPECT_EQ(problems[1], "29 future labels, expected 30");
  EXPECT_NE(error_of([&] { validate_sample(sample, 20, 30); }).find("sample scene/veh-1@101.000: 2 problems"),
            std::string::npos);
}

TEST(SampleValidation, MapKeyMustBeAPlainFileName) {
  Sample sample = synthetic_sample("scene", 1, labels_with(Action::cruise, 0, 0));
  sample.map_key = "../elsewhere.xml";
  EXPECT_EQ(sample_problems(sample, 20, 30).size(), 1u);
}

TEST(WeightClass, LaneChangeOutweighsTurnAsInThePaper) {
  EXPECT_EQ(weight_class(labels_with(Action::cruise, 0, 0)), WeightClass::plain);
  EXPECT_EQ(weight_class(labels_with(Action::turn_right, 3, 2)), WeightClass::turn);
  std::vector<Action> both = labels_with(Action::turn_left, 0, 10);
  both[20] = Action::change_left;
  EXPECT_EQ(weight_class(both), WeightClass::lane_change);
  const SamplingWeights weights;
  EXPECT_EQ(weights.of(WeightClass::plain), 1.0);
  EXPECT_EQ(weights.of(WeightClass::turn), 3.0);
  EXPECT_EQ(weights.of(WeightClass::lane_change), 10.0);
}

TEST(Fnv1a64, MatchesTheReferenceValues) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(to_hex(fnv1a64("foobar")), "85944171f73967e8");
}

class ShardFile : public ::testing::Test {
 protected:
  void SetUp() override {
    ShardWriter writer(path, 12, "train");
    for (int i = 0; i < 3; ++i) {
      samples.push_back(synthetic_sample("scene", i, labels_with(Action::turn_left, i, 5)));
      writer.add(samples.back());
    }
    writer.add_excluded("off map", 2);
    info = writer.commit();
  }
  TempDir dir{"shard_test"};
  std::filesystem::path path = dir / "shard-000012.bin";
  std::vector<Sample> samples;
  ShardInfo info;
};

TEST_F(ShardFile, ReadsBackTheSamplesInOrderWithTheirLocations) {
  EXPECT_EQ(info.sample_count, 3u);
  EXPECT_EQ(info.size_bytes, std::filesystem::file_size(path));
  std::vector<Sample> read;
  std::vector<RecordLocation> locations;
  const ShardInfo again = read_shard(path, [&](const RecordLocation& location, std::string_view record) {
    read.push_back(decode_sample(record, "test"));
    locations.push_back(location);
  });
  EXPECT_EQ(read, samples);
  EXPECT_EQ(again.unit, 12u);
  EXPECT_EQ(again.split, "train");
  EXPECT_EQ(again.checksum, info.checksum);
  EXPECT_EQ(again.excluded, (WindowCounts{{"off map", 2}}));
  EXPECT_EQ(decode_sample(read_record(path, locations[1]), "test"), samples[1]);
}

TEST_F(ShardFile, CorruptedByteIsABadChecksumNamingTheFile) {
  overwrite_byte(path, 60, '\x7f');
  const std::string message = error_of([&] { verify_shard(path); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("bad checksum"), std::string::npos) << message;
}

TEST_F(ShardFile, TruncatedFileIsABadChecksum) {
  std::filesystem::resize_file(path, info.size_bytes - 10);
  EXPECT_NE(error_of([&] { verify_shard(path); }).find("bad checksum"), std::string::npos);
}

TEST_F(ShardFile, WrongVersionIsNamedBeforeTheChecksum) {
  overwrite_byte(path, 8, '\x03');  // format version field: 3
  const std::string message = error_of([&] { verify_shard(path); });
  EXPECT_NE(message.find(path.string() + ": shard format version 3, expected 1"), std::string::npos) << message;
}

TEST_F(ShardFile, OtherFileIsNotAShard) {
  overwrite_byte(path, 0, 'X');
  EXPECT_NE(error_of([&] { verify_shard(path); }).find("not an actseq shard (bad magic)"), std::string::npos);
}

TEST_F(ShardFile, RandomAccessToACorruptedRecordIsRefused) {
  std::vector<RecordLocation> locations;
  read_shard(path, [&](const RecordLocation& l, std::string_view) { locations.push_back(l); });
  overwrite_byte(path, locations[2].offset + 5, 'Z');
  EXPECT_NE(error_of([&] { read_record(path, locations[2]); }).find("bad checksum of the record"), std::string::npos);
}

TEST(ShardWriterTest, AbandonedWriterLeavesNoFile) {
  TempDir dir{"shard_abandon"};
  {
    ShardWriter writer(dir / "shard-000001.bin", 1, "val");
    writer.add(synthetic_sample("scene", 1, labels_with(Action::cruise, 0, 0)));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace actseq::data
