// The predictions file (preds.bin): per-step action probabilities for the samples of one dataset split, written by
// `actseq predict` and by the baselines, read by `actseq eval`.
//
// Layout (little-endian):
//   "ACTPRED" (7 bytes) | u32 format version (1) | u32 steps (30) | u32 classes (5, data::Action's order)
//   | u64 content hash of the dataset (Manifest::content_hash) | split (u32 length + bytes)
//   | source, the model or baseline that predicted (u32 length + bytes, e.g. "knn-50")
//   | u64 count | count x (u64 position of the sample in the split, steps x classes float32, step-major)
//   | u64 FNV-1a 64 of every byte before it (as the dataset's index.bin)
// Positions strictly increase. Every probability is finite and in [0, 1]; each step's classes sum to 1 within
// kProbabilitySumTolerance. The reader refuses anything else, naming the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/shard.hpp"

namespace actseq {
class AtomicFileWriter;
}

namespace actseq::predictor {

inline constexpr std::uint32_t kPredictionsFormatVersion = 1;
inline constexpr double kProbabilitySumTolerance = 1e-3;  // float32 softmax and k-NN means sum to 1 within 1e-6
inline constexpr std::size_t kMaxSourceNameBytes = 256;

struct PredictionsHeader {
  std::uint64_t dataset_content_hash = 0;
  std::string split;
  std::string source;
  std::size_t steps = 30;
};

// The file in memory: one row of steps x 5 probabilities per predicted sample.
struct Predictions {
  PredictionsHeader header;
  std::vector<std::uint64_t> positions;  // position of each row's sample in the split
  std::vector<float> probabilities;      // size() x steps x 5, row after row

  std::size_t size() const { return positions.size(); }
  std::size_t row_values() const { return header.steps * data::action_count; }
  std::span<const float> row(std::size_t i) const { return {probabilities.data() + i * row_values(), row_values()}; }
};

// What is wrong with one row of steps x 5 probabilities ("step 3: class ll is 1.2, above 1"), nullopt when it is a
// distribution at every step.
std::optional<std::string> probability_problem(std::span<const float> row, std::size_t steps);

// Streams a predictions file of `count` rows; commit() writes the trailer and renames it into place (atomic).
// ConfigError naming the file for a bad header, a row that is not a distribution, positions that do not increase,
// or a row count other than `count` at commit.
class PredictionsWriter {
 public:
  PredictionsWriter(std::filesystem::path path, PredictionsHeader header, std::uint64_t count);
  PredictionsWriter(const PredictionsWriter&) = delete;
  PredictionsWriter& operator=(const PredictionsWriter&) = delete;
  ~PredictionsWriter();

  void add(std::uint64_t position, std::span<const float> probabilities);
  void commit();

 private:
  void put(const std::string& bytes);

  std::filesystem::path path_;
  PredictionsHeader header_;
  std::uint64_t count_ = 0;
  std::uint64_t added_ = 0;
  std::optional<std::uint64_t> last_position_;
  data::Fnv1a64 hash_;
  std::unique_ptr<AtomicFileWriter> file_;
};

void write_predictions(const Predictions& predictions, const std::filesystem::path& path);

// InputError naming the file for a wrong magic, version, class count or trailer, truncation or trailing bytes,
// a row that is not a distribution (with its position and step), or positions that do not increase.
Predictions read_predictions(const std::filesystem::path& path);

}  // namespace actseq::predictor
