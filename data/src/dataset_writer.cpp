// Writing a dataset folder: build.json, resumable per-unit shards, stored maps; finalize() adds index and manifest.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <nlohmann/json.hpp>
#include <set>
#include <unordered_map>
#include <unordered_set>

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
using nlohmann::json;

namespace {

std::string shard_file_name(BuildUnit unit) { return fmt::format("shard-{:06}.bin", unit.value()); }

// Unit number of "shard-000123.bin"; nullopt for any other name.
std::optional<std::uint32_t> unit_of_shard_name(const std::string& name) {
  constexpr std::string_view prefix = "shard-";
  constexpr std::string_view suffix = ".bin";
  if (name.size() != prefix.size() + 6 + suffix.size() || !name.starts_with(prefix) || !name.ends_with(suffix))
    return std::nullopt;
  std::uint32_t unit = 0;
  const char* begin = name.data() + prefix.size();
  const auto [end, ec] = std::from_chars(begin, begin + 6, unit);
  if (ec != std::errc() || end != begin + 6) return std::nullopt;
  return unit;
}

// Temp files and folders of killed writers (core's remove_stale_temporaries: only names actseq provably made);
// those of live processes (a parallel worker) stay.
void remove_stale_temp_files(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_directory(dir, ec)) remove_stale_temporaries(dir);
}

std::vector<fs::path> split_directories(const fs::path& root) {
  std::vector<fs::path> dirs;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return dirs;
  for (const fs::directory_entry& entry : fs::directory_iterator(root))
    if (entry.is_directory() && valid_split_name(entry.path().filename().string())) dirs.push_back(entry.path());
  std::sort(dirs.begin(), dirs.end());
  return dirs;
}

// Names of the options that differ, for the "resumed with other options" message.
std::vector<std::string> option_differences(const json& stored, const json& requested) {
  std::vector<std::string> out;
  const json patch = json::diff(stored, requested);
  for (const json& op : patch) {
    const std::string path = op.at("path").get<std::string>();
    const json::json_pointer pointer(path);
    const std::string was = stored.contains(pointer) ? stored.at(pointer).dump() : "(none)";
    const std::string now = requested.contains(pointer) ? requested.at(pointer).dump() : "(none)";
    out.push_back(fmt::format("{} was {}, now {}", path, was, now));
  }
  return out;
}

void require_map_key(const std::string& key) {
  if (key.empty() || key.front() == '.' || key.find_first_of("/\\") != std::string::npos)
    throw InputError(fmt::format("map key '{}' is not a plain file name", key));
}

}  // namespace

void UnitWriter::add(const Sample& sample) {
  validate_sample(sample, window_.observed_steps, window_.future_steps);
  shard_.add(sample);
}

// ---------------------------------------------------------------------------------------------------------------
// DatasetWriter

DatasetWriter::DatasetWriter(fs::path root, DatasetBuildOptions options)
    : root_(std::move(root)), options_(std::move(options)) {
  options_.validate();
  std::error_code ec;
  fs::create_directories(root_, ec);
  if (ec) throw IoError("cannot create dataset folder " + root_.string() + ": " + ec.message());
  const fs::path build_file = root_ / kBuildFile;
  const json requested = {{"format", "actseq-dataset-build"},
                          {"version", kDatasetFormatVersion},
                          {"build", detail::build_to_json(options_)}};
  if (fs::exists(build_file)) {
    json stored;
    try {
      stored = json::parse(read_file(build_file));
    } catch (const json::exception& e) {
      throw InputError(build_file.string(), std::nullopt, e.what());
    }
    if (stored != requested)
      throw ConfigError(fmt::format("{} holds a build with other options; use a new folder or the same options: {}",
                                    root_.string(), describe(option_differences(stored, requested))));
  } else {
    write_file_atomically(build_file, detail::dump(requested));
  }
  fs::remove(root_ / kManifestFile, ec);  // from now on the folder is a build in progress
  remove_stale_temp_files(root_);
  remove_stale_temp_files(root_ / kMapsDir);
  remove_stale_temp_files(root_ / kSignalsDir);
  for (const fs::path& dir : split_directories(root_)) remove_stale_temp_files(dir);
}

std::optional<fs::path> DatasetWriter::find_shard(BuildUnit unit) const {
  std::optional<fs::path> found;
  for (const fs::path& dir : split_directories(root_)) {
    const fs::path candidate = dir / shard_file_name(unit);
    if (!fs::exists(candidate)) continue;
    if (found)
      throw InputError(
          fmt::format("unit {} has two shards: {} and {}", unit.value(), found->string(), candidate.string()));
    found = candidate;
  }
  return found;
}

bool DatasetWriter::has_unit(BuildUnit unit) {
  const std::optional<fs::path> path = find_shard(unit);
  if (!path) return false;
  try {
    const ShardInfo info = verify_shard(*path);
    if (info.unit != unit.value() || info.split != path->parent_path().filename().string())
      throw InputError(path->string(), std::nullopt, fmt::format("holds unit {} of split '{}'", info.unit, info.split));
    return true;
  } catch (const InputError& e) {
    discarded_.push_back(e.what());
    std::error_code ec;
    fs::remove(*path, ec);
    return false;
  }
}

std::vector<BuildUnit> DatasetWriter::missing_units() {
  std::vector<BuildUnit> missing;
  for (std::uint32_t u = 0; u < options_.unit_count; ++u)
    if (!has_unit(BuildUnit{u})) missing.push_back(BuildUnit{u});
  return missing;
}

bool DatasetWriter::drop_unit(BuildUnit unit) {
  const std::optional<fs::path> path = find_shard(unit);
  return path && fs::remove(*path);
}

void DatasetWriter::add_map(const std::string& key, std::string_view contents) {
  require_map_key(key);
  const fs::path path = root_ / kMapsDir / key;
  if (fs::exists(path)) {
    if (read_file(path) == contents) return;
    throw InputError(fmt::format("map '{}' is already stored in {} with other contents", key, path.string()));
  }
  write_file_atomically(path, contents);
}

void DatasetWriter::add_map_file(const std::string& key, const fs::path& source) { add_map(key, read_file(source)); }

void DatasetWriter::add_signals(const std::string& map_key, std::string_view contents) {
  require_map_key(map_key);
  (void)parse_signal_record(contents, fmt::format("signals for map '{}'", map_key));  // never store a bad record
  const fs::path path = root_ / kSignalsDir / detail::signals_file_name(map_key);
  if (fs::exists(path)) {
    if (read_file(path) == contents) return;
    throw InputError(
        fmt::format("signals of map '{}' are already stored in {} with other contents", map_key, path.string()));
  }
  write_file_atomically(path, contents);
}

UnitWriter DatasetWriter::begin_unit(BuildUnit unit, const std::string& split) {
  if (unit.value() >= options_.unit_count)
    throw ConfigError(fmt::format("unit {} is outside the build's {} units", unit.value(), options_.unit_count));
  if (!valid_split_name(split))
    throw ConfigError(
        fmt::format("split name '{}' is not lowercase letters, digits, '_' or '-' (and not 'maps')", split));
  if (const std::optional<fs::path> existing = find_shard(unit);
      existing && existing->parent_path().filename() != split)
    throw ConfigError(
        fmt::format("unit {} already has a shard in another split: {}", unit.value(), existing->string()));
  return UnitWriter(ShardWriter(root_ / split / shard_file_name(unit), unit.value(), split), options_.window);
}

ShardInfo DatasetWriter::write_unit(BuildUnit unit, const std::string& split, std::span<const Sample> samples,
                                    const WindowCounts& excluded) {
  UnitWriter writer = begin_unit(unit, split);
  for (const Sample& sample : samples) writer.add(sample);
  for (const auto& [reason, count] : excluded) writer.add_excluded(reason, count);
  return writer.commit();
}

Manifest DatasetWriter::finalize() {
  remove_stale_temp_files(root_);
  remove_stale_temp_files(root_ / kMapsDir);
  remove_stale_temp_files(root_ / kSignalsDir);

  // Shards by unit, with their split from the folder they are in.
  std::map<std::uint32_t, fs::path> shards;
  std::vector<std::string> problems;
  for (const fs::path& dir : split_directories(root_)) {
    remove_stale_temp_files(dir);
    for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      const std::optional<std::uint32_t> unit = unit_of_shard_name(name);
      if (!unit) continue;  // a live worker's temp file
      if (*unit >= options_.unit_count)
        problems.push_back(
            fmt::format("{} is outside the build's {} units", entry.path().string(), options_.unit_count));
      else if (const auto [it, inserted] = shards.emplace(*unit, entry.path()); !inserted)
        problems.push_back(
            fmt::format("unit {} has two shards: {} and {}", *unit, it->second.string(), entry.path().string()));
    }
  }
  std::vector<std::string> missing;
  for (std::uint32_t u = 0; u < options_.unit_count; ++u)
    if (!shards.contains(u)) missing.push_back(std::to_string(u));
  if (!missing.empty())
    problems.insert(
        problems.begin(),
        fmt::format("build incomplete: {} of {} units missing (units {}{})", missing.size(), options_.unit_count,
                    fmt::join(missing.begin(), missing.begin() + std::min<std::size_t>(missing.size(), 20), ", "),
                    missing.size() > 20 ? ", ..." : ""));
  if (!problems.empty()) throw ConfigError(root_.string() + ": " + describe(problems));

  Manifest manifest;
  manifest.build = options_;

  std::error_code ec;
  std::set<std::string> map_keys;
  if (fs::is_directory(root_ / kMapsDir, ec))
    for (const fs::directory_entry& entry : fs::directory_iterator(root_ / kMapsDir))
      if (entry.is_regular_file() && !is_temporary_name(entry.path().filename().string()))
        map_keys.insert(entry.path().filename().string());
  for (const std::string& key : map_keys) {
    const detail::FileChecksum c = detail::checksum_file(root_ / kMapsDir / key);
    manifest.maps.push_back({key, c.bytes, c.checksum});
  }
  std::set<std::string> signal_keys;  // by map key: the manifest lists them sorted
  if (fs::is_directory(root_ / kSignalsDir, ec))
    for (const fs::directory_entry& entry : fs::directory_iterator(root_ / kSignalsDir)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_regular_file() && !is_temporary_name(name) && name.ends_with(".csv"))
        signal_keys.insert(name.substr(0, name.size() - 4));
    }
  for (const std::string& key : signal_keys) {
    if (!map_keys.contains(key))
      throw InputError(fmt::format("{}: signals for map '{}', which is not stored in {}",
                                   (root_ / kSignalsDir / detail::signals_file_name(key)).string(), key,
                                   (root_ / kMapsDir).string()));
    const detail::FileChecksum c = detail::checksum_file(root_ / kSignalsDir / detail::signals_file_name(key));
    manifest.signals.push_back({key, c.bytes, c.checksum});
  }

  // Per split, in manifest order: its index entries and its hash.
  std::vector<std::vector<IndexEntry>> split_entries;
  std::vector<Fnv1a64> split_hashes;
  std::unordered_map<std::string, std::size_t> split_of_scene;
  std::unordered_set<std::string> ids;

  for (const auto& shard_entry : shards) {
    const auto unit = shard_entry.first;
    const auto& path = shard_entry.second;  // plain variables: clang 14 cannot capture structured bindings
    const std::string split = path.parent_path().filename().string();
    const SplitEntry* known = manifest.find_split(split);
    if (!known) {
      manifest.splits.push_back({split, 0, 0, {}});
      split_entries.emplace_back();
      split_hashes.emplace_back();
    }
    const std::size_t split_index =
        known ? static_cast<std::size_t>(known - manifest.splits.data()) : manifest.splits.size() - 1;
    std::vector<IndexEntry>& entries = split_entries[split_index];
    Fnv1a64& split_hash = split_hashes[split_index];
    const std::uint32_t shard_ordinal = static_cast<std::uint32_t>(manifest.shards.size());

    const ShardInfo info = read_shard(path, [&](const RecordLocation& location, std::string_view record) {
      const std::string source = fmt::format("{} (record at offset {})", path.string(), location.offset);
      const Sample sample = decode_sample(record, source);
      const std::vector<std::string> sample_errors =
          sample_problems(sample, options_.window.observed_steps, options_.window.future_steps);
      if (!sample_errors.empty())
        throw InputError(source, std::nullopt, "sample " + sample_id(sample) + ": " + describe(sample_errors));
      if (!map_keys.contains(sample.map_key))
        throw InputError(source, std::nullopt,
                         fmt::format("sample {} refers to map '{}', which is not stored in {}", sample_id(sample),
                                     sample.map_key, (root_ / kMapsDir).string()));
      if (!ids.insert(sample_id(sample)).second)
        throw InputError(source, std::nullopt, fmt::format("sample {} appears twice", sample_id(sample)));
      const auto [scene, inserted] = split_of_scene.emplace(sample.scene, split_index);
      if (!inserted && scene->second != split_index)
        throw InputError(source, std::nullopt,
                         fmt::format("scene '{}' has samples in splits '{}' and '{}': splits must not share scenes",
                                     sample.scene, manifest.splits[scene->second].name, split));
      entries.push_back({shard_ordinal, location, weight_class(sample.future_labels)});
      hash_record(split_hash, record);
    });
    if (info.unit != unit || info.split != split)
      throw InputError(path.string(), std::nullopt, fmt::format("holds unit {} of split '{}'", info.unit, info.split));

    SplitEntry& entry = manifest.splits[split_index];
    entry.samples += info.sample_count;
    for (const auto& [reason, count] : info.excluded) entry.excluded[reason] += count;
    manifest.shards.push_back({BuildUnit{unit}, split, split + "/" + path.filename().string(), info.sample_count,
                               info.size_bytes, info.checksum, info.excluded});
  }
  for (std::size_t s = 0; s < manifest.splits.size(); ++s) manifest.splits[s].hash = split_hashes[s].value();
  ContentHasher content;
  for (const SplitEntry& s : manifest.splits) content.add_split(s.name, s.samples, s.hash);
  manifest.content_hash = content.value();
  const std::string index = detail::encode_index(manifest.splits, split_entries);
  manifest.index_bytes = index.size();
  manifest.index_checksum = fnv1a64(index);
  write_file_atomically(root_ / kIndexFile, index);
  write_file_atomically(root_ / kManifestFile, detail::dump(detail::manifest_to_json(manifest)));
  return manifest;
}

}  // namespace actseq::data
