// Shard files: the samples of one build unit in one binary file, versioned, checksummed, written atomically.
//
// Layout (little-endian):
//   "ACTSHARD" (8 bytes) | u32 format version | u32 unit number | split (u32 length + bytes)
//   records: sample_count x (u32 length + encode_sample bytes)
//   excluded windows: u32 n, n x (reason: u32 length + bytes, u64 count)
//   u64 sample_count | u64 offset of the excluded block | u64 FNV-1a 64 of every byte before it
// The checksum trails the file so a shard streams out in one pass (memory bounded by one record).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "actseq/data/sample.hpp"

namespace actseq {
class AtomicFileWriter;
}

namespace actseq::data {

inline constexpr std::uint32_t kShardFormatVersion = 1;

// FNV-1a 64 (Fowler, Noll, Vo): the checksum of shards and index, and the dataset's content hash.
class Fnv1a64 {
 public:
  void update(std::string_view bytes);
  std::uint64_t value() const { return state_; }

 private:
  std::uint64_t state_ = 0xcbf29ce484222325ull;
};
std::uint64_t fnv1a64(std::string_view bytes);
std::string to_hex(std::uint64_t value);  // 16 lowercase hex digits

// Candidate windows that did not become samples, by reason ("gap over 0.3 s ...", the labeler's reasons).
using WindowCounts = std::map<std::string, std::uint64_t>;

struct ShardInfo {
  std::uint32_t unit = 0;
  std::string split;
  std::uint64_t sample_count = 0;
  WindowCounts excluded;
  std::uint64_t checksum = 0;
  std::uint64_t size_bytes = 0;
};

// Where one record lies in its shard; `hash` is fnv1a64 of the record bytes (checked on random access).
struct RecordLocation {
  std::uint64_t offset = 0;  // of the record bytes, after their length prefix
  std::uint32_t length = 0;
  std::uint64_t hash = 0;
};

// Streams one shard to a temporary beside `path` (core/atomic_file.hpp); commit() renames it over `path`. Destroyed
// without commit (an exception, a stop), the temp file is removed; a killed process leaves it behind (DatasetWriter
// cleans).
class ShardWriter {
 public:
  ShardWriter(std::filesystem::path path, std::uint32_t unit, std::string split);
  ShardWriter(ShardWriter&&) noexcept;
  ShardWriter& operator=(ShardWriter&&) noexcept;
  ~ShardWriter();

  void add(const Sample& sample);
  void add_excluded(const std::string& reason, std::uint64_t count = 1);
  std::uint64_t sample_count() const { return info_.sample_count; }
  const std::filesystem::path& path() const { return path_; }
  ShardInfo commit();

 private:
  void write(std::string_view bytes);

  std::filesystem::path path_;
  std::unique_ptr<AtomicFileWriter> file_;
  Fnv1a64 checksum_;
  std::uint64_t offset_ = 0;
  ShardInfo info_;
};

// Checks magic, format version, layout and checksum reading the file once in fixed-size chunks. Throws
// InputError naming the file: "not an actseq shard (bad magic)", "format version 3, expected 1", "bad checksum
// (file truncated or corrupted)"; IoError when it cannot be read.
ShardInfo verify_shard(const std::filesystem::path& path);

// verify_shard, then every record in order with its location. Memory: one record at a time.
ShardInfo read_shard(const std::filesystem::path& path,
                     const std::function<void(const RecordLocation&, std::string_view record)>& on_record);

// One record by location (random access); throws InputError naming file and offset when its hash differs.
std::string read_record(const std::filesystem::path& path, const RecordLocation& location);
// The same from a stream open on the shard at `path` (readers that keep shards open: no open per record).
std::string read_record(std::ifstream& in, const std::filesystem::path& path, const RecordLocation& location);

}  // namespace actseq::data
