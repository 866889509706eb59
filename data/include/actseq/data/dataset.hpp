// The dataset folder: shards per build unit, stored maps, manifest and random-access index; resumable writer
// and streaming reader.
//
//   OUT/build.json               build options, written when a build starts; a resumed build must match it
//   OUT/maps/<key>               map files the samples refer to (Sample::map_key), as given (e.g. AV1 XML)
//   OUT/signals/<key>.csv        traffic-light states of the recording on map <key> (signals.hpp), where the
//                                source has them (SUMO builds); none: the dataset has no signal states
//   OUT/<split>/shard-000123.bin the samples of unit 123 (shard.hpp)
//   OUT/index.bin                per split, every sample's (shard, offset, length, hash, weight class)
//   OUT/manifest.json            written last by finalize(): a folder without it is an unfinished build
//
// Builds are deterministic and resumable: every unit (a chunk of input files, a simulation run) has a stable
// number and its own shard, written atomically; finalize() reads the shards in unit order, so the folder is
// byte-identical however the units were scheduled, interrupted and resumed.
//
// index.bin (little-endian): "ACTINDEX" | u32 version | u32 split count | per split: name (u32 length + bytes),
// u64 count, count x (u32 shard ordinal in the manifest, u64 offset, u32 length, u64 record hash, u8 weight
// class) | u64 FNV-1a 64 of every byte before it.
//
// Signal records are side files: they are in the manifest ("signals", only when there are any, so a dataset
// without them has the manifest of the format before them) with size and checksum like the maps, and not in the
// content hash, which covers the samples alone.
//
// Content hash: FNV-1a 64 over, per split in manifest order, name (u32 length + bytes), u64 sample count and
// u64 split hash; a split hash is FNV-1a 64 over its records (u32 length + bytes) in order.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/core/strong_type.hpp"
#include "actseq/data/sample.hpp"
#include "actseq/data/shard.hpp"
#include "actseq/data/signals.hpp"
#include "actseq/data/window.hpp"

namespace actseq::data {

inline constexpr std::uint32_t kDatasetFormatVersion = 1;

using BuildUnit = StrongIndex<struct BuildUnitTag>;

struct DatasetBuildOptions {
  std::uint32_t unit_count = 0;  // the dataset is units 0 .. unit_count - 1; finalize() needs all of them
  WindowSpec window;             // every sample must have its step counts
  // Recorded in build.json and the manifest (input list, labeler settings, seed, ...): a resumed build with
  // different values is refused instead of mixing two datasets.
  std::map<std::string, std::string> parameters;
  void validate() const;  // throws ConfigError
};

// The hash rules above, for recomputing them from the records.
void hash_record(Fnv1a64& split_hash, std::string_view record);
class ContentHasher {
 public:
  void add_split(std::string_view name, std::uint64_t samples, std::uint64_t split_hash);
  std::uint64_t value() const { return fnv1a64(bytes_); }

 private:
  std::string bytes_;
};

// "train", "val", "test_2": lowercase letters, digits, '_' and '-', at most 64 characters, not "maps" or
// "signals".
bool valid_split_name(std::string_view name);

struct ShardEntry {
  BuildUnit unit;
  std::string split;
  std::string file;  // relative to the dataset folder
  std::uint64_t samples = 0;
  std::uint64_t bytes = 0;
  std::uint64_t checksum = 0;
  WindowCounts excluded;
};

struct MapEntry {
  std::string key;
  std::uint64_t bytes = 0;
  std::uint64_t checksum = 0;
};

// The traffic-light states of the recording on one stored map (OUT/signals/<map_key>.csv).
struct SignalEntry {
  std::string map_key;
  std::uint64_t bytes = 0;
  std::uint64_t checksum = 0;
};

struct SplitEntry {
  std::string name;
  std::uint64_t samples = 0;
  std::uint64_t hash = 0;  // split hash (see above)
  WindowCounts excluded;   // candidate windows of this split that are not samples, by reason
};

struct Manifest {
  std::uint32_t version = kDatasetFormatVersion;
  DatasetBuildOptions build;
  std::vector<SplitEntry> splits;    // in order of first appearance in unit order
  std::vector<ShardEntry> shards;    // in unit order
  std::vector<MapEntry> maps;        // sorted by key
  std::vector<SignalEntry> signals;  // sorted by map key; empty: no signal states (datasets before them, Argoverse)
  std::uint64_t index_bytes = 0;
  std::uint64_t index_checksum = 0;
  std::uint64_t content_hash = 0;

  const SplitEntry* find_split(std::string_view name) const;
};

// One sample's entry in index.bin: where its record is, and its weight class for sampling.
struct IndexEntry {
  std::uint32_t shard = 0;  // ordinal in Manifest::shards
  RecordLocation location;
  WeightClass weight_class = WeightClass::plain;
};

// Streams one unit's samples into its shard (validating each against the window spec); commit() publishes it.
class UnitWriter {
 public:
  UnitWriter(ShardWriter shard, WindowSpec window) : shard_(std::move(shard)), window_(window) {}
  void add(const Sample& sample);  // validate_sample, then append
  void add_excluded(const std::string& reason, std::uint64_t count = 1) { shard_.add_excluded(reason, count); }
  ShardInfo commit() { return shard_.commit(); }

 private:
  ShardWriter shard_;
  WindowSpec window_;
};

class DatasetWriter {
 public:
  // Creates OUT or resumes the build in it: refuses (ConfigError) when build.json records other options,
  // removes manifest.json (the folder is being changed) and temp files left by killed processes.
  DatasetWriter(std::filesystem::path root, DatasetBuildOptions options);

  // True when the unit's shard exists and verifies (resume skips the unit). A shard that fails verification
  // is deleted and reported by discarded_shards(), so the unit is built again.
  bool has_unit(BuildUnit unit);
  std::vector<BuildUnit> missing_units();
  // Removes the unit's shard from whichever split folder holds it, so that the unit is built again; false when it
  // has none.
  bool drop_unit(BuildUnit unit);
  const std::vector<std::string>& discarded_shards() const { return discarded_; }

  // Stores a map under OUT/maps/<key> (atomically). Storing the same bytes again is a no-op; different bytes
  // under an existing key is an InputError.
  void add_map(const std::string& key, std::string_view contents);
  void add_map_file(const std::string& key, const std::filesystem::path& source);
  // Stores the traffic-light states of the recording on map `map_key` (the text of signals.hpp, checked) under
  // OUT/signals/<map_key>.csv, atomically; the same bytes again are a no-op, other bytes an InputError. finalize()
  // refuses a record whose map is not stored.
  void add_signals(const std::string& map_key, std::string_view contents);

  // Streaming: one shard for the unit under OUT/<split>/. Throws ConfigError for a unit outside
  // [0, unit_count), a bad split name, or a unit that already has a shard in another split.
  UnitWriter begin_unit(BuildUnit unit, const std::string& split);
  ShardInfo write_unit(BuildUnit unit, const std::string& split, std::span<const Sample> samples,
                       const WindowCounts& excluded = {});

  // Reads every shard in unit order (verifying checksums, samples and map keys; no scene in two splits; no
  // sample twice), writes index.bin, then manifest.json. Throws ConfigError listing missing units if the
  // build is incomplete. Memory: the index plus one record.
  Manifest finalize();

  const std::filesystem::path& root() const { return root_; }

 private:
  std::optional<std::filesystem::path> find_shard(BuildUnit unit) const;

  std::filesystem::path root_;
  DatasetBuildOptions options_;
  std::vector<std::string> discarded_;
};

// Shard files kept open for one reading thread's DatasetReader::get calls: a random read then opens no file (on the
// 2-core VM a SUMO sample's read took 17 us, 12 us with its shard open). Not thread-safe: one per thread. Keeps up
// to 16 shards open.
class ShardStreams {
 public:
  ShardStreams();
  ~ShardStreams();
  ShardStreams(ShardStreams&&) noexcept;
  ShardStreams& operator=(ShardStreams&&) noexcept;

 private:
  friend class DatasetReader;
  struct Open;
  std::unique_ptr<Open> open_;
};

// Read side: opening checks the manifest (format version, index checksum, shard and map sizes) without
// reading the shards; records are verified against their hash as they are read. Thread-safe: const methods
// open their own file streams.
class DatasetReader {
 public:
  explicit DatasetReader(std::filesystem::path root);

  const Manifest& manifest() const { return manifest_; }
  const std::filesystem::path& root() const { return root_; }
  std::vector<std::string> splits() const;
  bool has_split(std::string_view split) const;
  std::size_t size(std::string_view split) const;  // ConfigError naming the known splits if unknown

  // Random access by position within a split (0 .. size - 1).
  Sample get(std::string_view split, std::size_t i) const;
  // The same through `streams` (one per thread), which keep the shards open between reads.
  Sample get(std::string_view split, std::size_t i, ShardStreams& streams) const;
  WeightClass weight_class(std::string_view split, std::size_t i) const;
  // One weight per sample of the split, for a weighted random sampler.
  std::vector<double> sampling_weights(std::string_view split, const SamplingWeights& weights = {}) const;

  // Streaming, in index order, one record in memory at a time.
  void for_each(std::string_view split, const std::function<void(const Sample&)>& visit) const;
  void for_each_record(std::string_view split, const std::function<void(std::string_view record)>& visit) const;

  // Path of a stored map (Sample::map_key); InputError if the manifest has no such map.
  std::filesystem::path map_path(const std::string& key) const;
  // True when the dataset records traffic-light states (a SUMO build since they exist): then a map without a record
  // has no signals; false: signal states are unknown for every sample.
  bool has_signals() const { return !manifest_.signals.empty(); }
  // The traffic-light states of the recording on map `map_key` (checked against the manifest's checksum and
  // parsed); nullopt when the dataset has no record for it.
  std::optional<SignalRecord> signals(const std::string& map_key) const;

  // Reads everything: every shard's checksum against the file and the manifest, every map's checksum.
  void verify() const;

 private:
  const std::vector<IndexEntry>& entries(std::string_view split) const;
  std::filesystem::path shard_path(std::uint32_t shard) const;

  std::filesystem::path root_;
  Manifest manifest_;
  std::map<std::string, std::vector<IndexEntry>, std::less<>> index_;
};

}  // namespace actseq::data
