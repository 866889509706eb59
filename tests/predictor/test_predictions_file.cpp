// The predictions file: round trip, and every kind of damage refused with one line naming the file.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/shard.hpp"
#include "actseq/predictor/predictions.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::predictor {
namespace {

namespace fs = std::filesystem;

// Three samples (positions 0, 2, 5) of 30 steps: sample i puts 0.6 on class i % 5, 0.1 on the others.
Predictions three_rows() {
  Predictions p;
  p.header = {0x1234abcd5678ef00ull, "test", "knn-9", 30};
  for (std::uint64_t position : {0u, 2u, 5u}) {
    p.positions.push_back(position);
    for (std::size_t t = 0; t < 30; ++t)
      for (std::size_t c = 0; c < 5; ++c) p.probabilities.push_back(c == position % 5 ? 0.6f : 0.1f);
  }
  return p;
}

std::string read_error(const fs::path& path) {
  try {
    read_predictions(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// Rewrites the trailer so that a deliberately changed body passes the checksum (to reach the row checks).
void fix_trailer(std::string& bytes) {
  const std::uint64_t hash = data::fnv1a64(std::string_view(bytes).substr(0, bytes.size() - 8));
  for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + i] = static_cast<char>((hash >> (8 * i)) & 0xffu);
}

// Offset of the first probability of row `row` of three_rows() (header: 7 + 4 + 4 + 4 + 8 + (4 + 4) + (4 + 5) + 8).
std::size_t value_offset(std::size_t row, std::size_t value) {
  constexpr std::size_t header = 7 + 4 + 4 + 4 + 8 + 8 + 9 + 8;
  return header + row * (8 + 150 * 4) + 8 + 4 * value;
}

void set_float(std::string& bytes, std::size_t offset, float v) {
  const auto bits = std::bit_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i)
    bytes[offset + static_cast<std::size_t>(i)] = static_cast<char>((bits >> (8 * i)) & 0xffu);
}

TEST(PredictionsFile, RoundTripKeepsHeaderPositionsAndEveryValue) {
  const test::ScratchDir dir("predictions_round_trip");
  const Predictions written = three_rows();
  write_predictions(written, dir / "preds.bin");
  EXPECT_EQ(fs::file_size(dir / "preds.bin"), 52u + 3 * (8 + 150 * 4) + 8);  // header, rows, trailer
  const Predictions read = read_predictions(dir / "preds.bin");
  EXPECT_EQ(read.header.dataset_content_hash, written.header.dataset_content_hash);
  EXPECT_EQ(read.header.split, "test");
  EXPECT_EQ(read.header.source, "knn-9");
  EXPECT_EQ(read.header.steps, 30u);
  EXPECT_EQ(read.positions, written.positions);
  EXPECT_EQ(read.probabilities, written.probabilities);
  EXPECT_FLOAT_EQ(read.row(2)[0], 0.6f);  // position 5: class 0
}

TEST(PredictionsFile, TruncatedFileIsRefusedNamingIt) {
  const test::ScratchDir dir("predictions_truncated");
  write_predictions(three_rows(), dir / "preds.bin");
  const std::string bytes = read_file(dir / "preds.bin");
  write_file_atomically(dir / "cut.bin", bytes.substr(0, bytes.size() - 100));
  const std::string error = read_error(dir / "cut.bin");
  EXPECT_NE(error.find("cut.bin"), std::string::npos) << error;
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  write_file_atomically(dir / "head.bin", bytes.substr(0, 20));
  EXPECT_NE(read_error(dir / "head.bin").find("truncated at"), std::string::npos);
  write_file_atomically(dir / "longer.bin", bytes + "x");
  EXPECT_NE(read_error(dir / "longer.bin").find("rows need"), std::string::npos);
}

TEST(PredictionsFile, WrongTrailerOrMagicIsRefused) {
  const test::ScratchDir dir("predictions_trailer");
  write_predictions(three_rows(), dir / "preds.bin");
  std::string bytes = read_file(dir / "preds.bin");
  bytes[bytes.size() - 3] ^= 0x40;
  write_file_atomically(dir / "trailer.bin", bytes);
  EXPECT_NE(read_error(dir / "trailer.bin").find("checksum mismatch"), std::string::npos);
  write_file_atomically(dir / "magic.bin", "ACTINDEX" + bytes.substr(8));
  EXPECT_NE(read_error(dir / "magic.bin").find("not a predictions file"), std::string::npos);
}

TEST(PredictionsFile, ReaderRefusesRowsThatAreNotDistributions) {
  const test::ScratchDir dir("predictions_rows");
  write_predictions(three_rows(), dir / "preds.bin");
  const std::string good = read_file(dir / "preds.bin");
  const auto error_with = [&](std::size_t offset, float value) {
    std::string bytes = good;
    set_float(bytes, offset, value);
    fix_trailer(bytes);
    write_file_atomically(dir / "bad.bin", bytes);
    return read_error(dir / "bad.bin");
  };
  // Row 1 is position 2; value 3 * 5 + 3 is step 3, class ll.
  EXPECT_NE(error_with(value_offset(1, 18), std::numeric_limits<float>::quiet_NaN())
                .find("bad.bin: sample at position 2: step 3: class ll is not finite"),
            std::string::npos);
  EXPECT_NE(error_with(value_offset(1, 18), -0.1f).find("outside [0, 1]"), std::string::npos);
  EXPECT_NE(error_with(value_offset(2, 0), 0.9f).find("position 5: step 0: classes sum to 1.300000"),
            std::string::npos);
}

TEST(PredictionsFile, WriterRefusesBadRowsAndPositionsAndLeavesNoFile) {
  const test::ScratchDir dir("predictions_writer");
  Predictions p = three_rows();
  p.probabilities[7] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(write_predictions(p, dir / "inf.bin"), ConfigError);
  EXPECT_FALSE(fs::exists(dir / "inf.bin"));
  p = three_rows();
  p.positions[2] = 2;
  EXPECT_THROW(write_predictions(p, dir / "order.bin"), ConfigError);
  p = three_rows();
  p.header.split = "Test Split";
  EXPECT_THROW(write_predictions(p, dir / "split.bin"), ConfigError);
  PredictionsWriter short_writer(dir / "short.bin", three_rows().header, 2);
  short_writer.add(0, three_rows().row(0));
  EXPECT_THROW(short_writer.commit(), ConfigError);
  EXPECT_FALSE(fs::exists(dir / "short.bin"));
}

}  // namespace
}  // namespace actseq::predictor
