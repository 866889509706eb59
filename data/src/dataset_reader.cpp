// Reading a finished dataset folder: manifest and index checked on opening, records verified as they are read.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <fstream>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"
#include "dataset_files.hpp"

namespace actseq::data {

namespace fs = std::filesystem;
using detail::describe;
using detail::kBuildFile;
using detail::kIndexFile;
using detail::kManifestFile;
using detail::kMapsDir;
using detail::kSignalsDir;

DatasetReader::DatasetReader(fs::path root) : root_(std::move(root)) {
  const fs::path manifest_path = root_ / kManifestFile;
  if (!fs::exists(manifest_path))
    throw InputError(manifest_path.string(), std::nullopt,
                     fs::exists(root_ / kBuildFile) ? "missing: the build in this folder was not finalized"
                                                    : "missing: not an actseq dataset folder");
  manifest_ = detail::parse_manifest(read_file(manifest_path), manifest_path.string());

  std::vector<std::string> problems;
  for (const ShardEntry& s : manifest_.shards) {
    std::error_code ec;
    const std::uint64_t size = fs::file_size(root_ / s.file, ec);
    if (ec)
      problems.push_back(fmt::format("shard {} is missing", s.file));
    else if (size != s.bytes)
      problems.push_back(fmt::format("shard {} has {} bytes, the manifest says {}", s.file, size, s.bytes));
  }
  for (const MapEntry& m : manifest_.maps) {
    std::error_code ec;
    const std::uint64_t size = fs::file_size(root_ / kMapsDir / m.key, ec);
    if (ec)
      problems.push_back(fmt::format("map {} is missing", m.key));
    else if (size != m.bytes)
      problems.push_back(fmt::format("map {} has {} bytes, the manifest says {}", m.key, size, m.bytes));
  }
  for (const SignalEntry& e : manifest_.signals) {
    std::error_code ec;
    const std::string file = detail::signals_file_name(e.map_key);
    const std::uint64_t size = fs::file_size(root_ / kSignalsDir / file, ec);
    if (ec)
      problems.push_back(fmt::format("signals {} are missing", file));
    else if (size != e.bytes)
      problems.push_back(fmt::format("signals {} have {} bytes, the manifest says {}", file, size, e.bytes));
  }
  if (!problems.empty()) throw InputError(root_.string() + ": " + describe(problems));

  const fs::path index_path = root_ / kIndexFile;
  index_ = detail::decode_index(read_file(index_path), index_path.string(), manifest_);
}

std::vector<std::string> DatasetReader::splits() const {
  std::vector<std::string> names;
  for (const SplitEntry& s : manifest_.splits) names.push_back(s.name);
  return names;
}

bool DatasetReader::has_split(std::string_view split) const { return index_.find(split) != index_.end(); }

const std::vector<IndexEntry>& DatasetReader::entries(std::string_view split) const {
  const auto it = index_.find(split);
  if (it == index_.end()) {
    std::vector<std::string> names = splits();
    throw ConfigError(fmt::format("dataset {} has no split '{}' (it has: {})", root_.string(), split,
                                  names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
  }
  return it->second;
}

std::size_t DatasetReader::size(std::string_view split) const { return entries(split).size(); }

fs::path DatasetReader::shard_path(std::uint32_t shard) const { return root_ / manifest_.shards.at(shard).file; }

Sample DatasetReader::get(std::string_view split, std::size_t i) const {
  const std::vector<IndexEntry>& e = entries(split);
  if (i >= e.size())
    throw ConfigError(fmt::format("sample {} of split '{}' out of range ({} samples)", i, split, e.size()));
  const fs::path path = shard_path(e[i].shard);
  return decode_sample(read_record(path, e[i].location),
                       fmt::format("{} (record at offset {})", path.string(), e[i].location.offset));
}

struct ShardStreams::Open {
  std::map<std::uint32_t, std::ifstream> streams;  // by shard ordinal
};
ShardStreams::ShardStreams() : open_(std::make_unique<Open>()) {}
ShardStreams::~ShardStreams() = default;
ShardStreams::ShardStreams(ShardStreams&&) noexcept = default;
ShardStreams& ShardStreams::operator=(ShardStreams&&) noexcept = default;

Sample DatasetReader::get(std::string_view split, std::size_t i, ShardStreams& streams) const {
  constexpr std::size_t kMaxOpenShards = 16;  // file descriptors per thread
  const std::vector<IndexEntry>& e = entries(split);
  if (i >= e.size())
    throw ConfigError(fmt::format("sample {} of split '{}' out of range ({} samples)", i, split, e.size()));
  const fs::path path = shard_path(e[i].shard);
  std::map<std::uint32_t, std::ifstream>& open = streams.open_->streams;
  auto it = open.find(e[i].shard);
  if (it == open.end()) {
    if (open.size() >= kMaxOpenShards) open.clear();
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError("cannot open shard " + path.string());
    it = open.emplace(e[i].shard, std::move(in)).first;
  }
  return decode_sample(read_record(it->second, path, e[i].location),
                       fmt::format("{} (record at offset {})", path.string(), e[i].location.offset));
}

WeightClass DatasetReader::weight_class(std::string_view split, std::size_t i) const {
  const std::vector<IndexEntry>& e = entries(split);
  if (i >= e.size())
    throw ConfigError(fmt::format("sample {} of split '{}' out of range ({} samples)", i, split, e.size()));
  return e[i].weight_class;
}

std::vector<double> DatasetReader::sampling_weights(std::string_view split, const SamplingWeights& weights) const {
  weights.validate();
  std::vector<double> out;
  for (const IndexEntry& e : entries(split)) out.push_back(weights.of(e.weight_class));
  return out;
}

void DatasetReader::for_each_record(std::string_view split,
                                    const std::function<void(std::string_view record)>& visit) const {
  std::ifstream in;
  std::optional<std::uint32_t> open_shard;
  std::string record;
  for (const IndexEntry& e : entries(split)) {
    const fs::path path = shard_path(e.shard);
    if (open_shard != e.shard) {  // records of one shard are consecutive: one stream per shard
      in = std::ifstream(path, std::ios::binary);
      if (!in) throw IoError("cannot open shard " + path.string());
      open_shard = e.shard;
    }
    record.resize(e.location.length);
    in.seekg(static_cast<std::streamoff>(e.location.offset));
    in.read(record.data(), static_cast<std::streamsize>(record.size()));
    if (static_cast<std::size_t>(in.gcount()) != record.size() || fnv1a64(record) != e.location.hash)
      throw InputError(
          path.string(), std::nullopt,
          fmt::format("bad checksum of the record at offset {} (file corrupted or index stale)", e.location.offset));
    visit(record);
  }
}

void DatasetReader::for_each(std::string_view split, const std::function<void(const Sample&)>& visit) const {
  std::size_t i = 0;
  for_each_record(
      split, [&](std::string_view record) { visit(decode_sample(record, fmt::format("{} sample {}", split, i++))); });
}

fs::path DatasetReader::map_path(const std::string& key) const {
  for (const MapEntry& m : manifest_.maps)
    if (m.key == key) return root_ / kMapsDir / key;
  throw InputError(fmt::format("dataset {} stores no map '{}'", root_.string(), key));
}

std::optional<SignalRecord> DatasetReader::signals(const std::string& map_key) const {
  for (const SignalEntry& e : manifest_.signals) {
    if (e.map_key != map_key) continue;
    const fs::path path = root_ / kSignalsDir / detail::signals_file_name(map_key);
    const std::string text = read_file(path);
    if (text.size() != e.bytes || fnv1a64(text) != e.checksum)
      throw InputError(path.string(), std::nullopt, "bad checksum (does not match the manifest)");
    return parse_signal_record(text, path.string());
  }
  return std::nullopt;
}

void DatasetReader::verify() const {
  std::vector<std::string> problems;
  for (const ShardEntry& s : manifest_.shards) {
    try {
      const ShardInfo info = verify_shard(root_ / s.file);
      if (info.checksum != s.checksum || info.sample_count != s.samples)
        problems.push_back(fmt::format("{}: checksum or sample count differs from the manifest", s.file));
    } catch (const InputError& e) {
      problems.push_back(e.what());
    }
  }
  for (const MapEntry& m : manifest_.maps)
    if (detail::checksum_file(root_ / kMapsDir / m.key).checksum != m.checksum)
      problems.push_back(fmt::format("map {}: bad checksum (does not match the manifest)", m.key));
  for (const SignalEntry& e : manifest_.signals) {
    const std::string file = detail::signals_file_name(e.map_key);
    if (detail::checksum_file(root_ / kSignalsDir / file).checksum != e.checksum)
      problems.push_back(fmt::format("signals {}: bad checksum (does not match the manifest)", file));
  }
  if (!problems.empty()) throw InputError(root_.string() + ": " + describe(problems));
}

}  // namespace actseq::data
