#include "actseq/data/dataset.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "binary_io.hpp"

namespace actseq::data {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::string_view kIndexMagic = "ACTINDEX";
constexpr std::uint32_t kIndexVersion = 1;
constexpr const char* kBuildFile = "build.json";
constexpr const char* kManifestFile = "manifest.json";
constexpr const char* kIndexFile = "index.bin";
constexpr const char* kMapsDir = "maps";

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

// AtomicFileWriter temp names are "<file>.tmp.<pid>.<n>": the writing process, if it is still alive.
std::optional<pid_t> temp_file_owner(const std::string& name) {
  const std::size_t at = name.rfind(".tmp.");
  if (at == std::string::npos) return std::nullopt;
  const std::string_view rest = std::string_view(name).substr(at + 5);
  long pid = 0;
  const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), pid);
  if (ec != std::errc() || end == rest.data() || *end != '.') return std::nullopt;
  return static_cast<pid_t>(pid);
}

bool process_is_gone(pid_t pid) { return pid != ::getpid() && ::kill(pid, 0) == -1 && errno == ESRCH; }

// Temp files of killed writers; files of live processes (a parallel worker) stay.
void remove_stale_temp_files(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::optional<pid_t> owner = temp_file_owner(entry.path().filename().string());
    if (owner && process_is_gone(*owner)) fs::remove(entry.path(), ec);
  }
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

json window_to_json(const WindowSpec& w) {
  return {
      {"observed_steps", w.observed_steps}, {"future_steps", w.future_steps},         {"step_s", w.step_s},
      {"max_gap_s", w.max_gap_s},           {"edge_tolerance_s", w.edge_tolerance_s}, {"stride_steps", w.stride_steps}};
}

WindowSpec window_from_json(const json& j) {
  WindowSpec w;
  w.observed_steps = j.at("observed_steps").get<std::size_t>();
  w.future_steps = j.at("future_steps").get<std::size_t>();
  w.step_s = j.at("step_s").get<double>();
  w.max_gap_s = j.at("max_gap_s").get<double>();
  w.edge_tolerance_s = j.at("edge_tolerance_s").get<double>();
  w.stride_steps = j.at("stride_steps").get<std::size_t>();
  return w;
}

json build_to_json(const DatasetBuildOptions& o) {
  return {{"unit_count", o.unit_count}, {"window", window_to_json(o.window)}, {"parameters", o.parameters}};
}

DatasetBuildOptions build_from_json(const json& j) {
  DatasetBuildOptions o;
  o.unit_count = j.at("unit_count").get<std::uint32_t>();
  o.window = window_from_json(j.at("window"));
  o.parameters = j.at("parameters").get<std::map<std::string, std::string>>();
  return o;
}

std::uint64_t hash_from_json(const json& j, const std::string& source) {
  const std::string text = j.get<std::string>();
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value, 16);
  if (ec != std::errc() || end != text.data() + text.size() || text.size() != 16)
    throw InputError(source, std::nullopt, "bad hash '" + text + "' (16 hex digits expected)");
  return value;
}

json manifest_to_json(const Manifest& m) {
  json splits = json::array();
  for (const SplitEntry& s : m.splits)
    splits.push_back({{"name", s.name}, {"samples", s.samples}, {"hash", to_hex(s.hash)}, {"excluded", s.excluded}});
  json shards = json::array();
  for (const ShardEntry& s : m.shards)
    shards.push_back({{"unit", s.unit.value()},
                      {"split", s.split},
                      {"file", s.file},
                      {"samples", s.samples},
                      {"bytes", s.bytes},
                      {"checksum", to_hex(s.checksum)},
                      {"excluded", s.excluded}});
  json maps = json::array();
  for (const MapEntry& e : m.maps)
    maps.push_back({{"key", e.key}, {"bytes", e.bytes}, {"checksum", to_hex(e.checksum)}});
  return {{"format", "actseq-dataset"},
          {"version", m.version},
          {"build", build_to_json(m.build)},
          {"splits", splits},
          {"shards", shards},
          {"maps", maps},
          {"index", {{"file", kIndexFile}, {"bytes", m.index_bytes}, {"checksum", to_hex(m.index_checksum)}}},
          {"content_hash", to_hex(m.content_hash)}};
}

Manifest manifest_from_json(const json& j, const std::string& source) {
  Manifest m;
  m.build = build_from_json(j.at("build"));
  for (const json& s : j.at("splits"))
    m.splits.push_back({s.at("name").get<std::string>(), s.at("samples").get<std::uint64_t>(),
                        hash_from_json(s.at("hash"), source), s.at("excluded").get<WindowCounts>()});
  for (const json& s : j.at("shards"))
    m.shards.push_back({BuildUnit{s.at("unit").get<std::uint32_t>()}, s.at("split").get<std::string>(),
                        s.at("file").get<std::string>(), s.at("samples").get<std::uint64_t>(),
                        s.at("bytes").get<std::uint64_t>(), hash_from_json(s.at("checksum"), source),
                        s.at("excluded").get<WindowCounts>()});
  for (const json& e : j.at("maps"))
    m.maps.push_back(
        {e.at("key").get<std::string>(), e.at("bytes").get<std::uint64_t>(), hash_from_json(e.at("checksum"), source)});
  m.index_bytes = j.at("index").at("bytes").get<std::uint64_t>();
  m.index_checksum = hash_from_json(j.at("index").at("checksum"), source);
  m.content_hash = hash_from_json(j.at("content_hash"), source);
  return m;
}

std::string dump(const json& j) { return j.dump(2) + "\n"; }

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

struct FileChecksum {
  std::uint64_t bytes = 0;
  std::uint64_t checksum = 0;
};

FileChecksum checksum_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open " + path.string());
  Fnv1a64 hash;
  std::vector<char> buffer(1 << 20);
  std::uint64_t bytes = 0;
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hash.update(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())));
    bytes += static_cast<std::uint64_t>(in.gcount());
  }
  if (in.bad()) throw IoError("read failed for " + path.string());
  return {bytes, hash.value()};
}

// One problem as it is, several as "N problems: a; b".
std::string describe(const std::vector<std::string>& problems) {
  return problems.size() == 1 ? problems.front() : join_problems(problems);
}

void require_map_key(const std::string& key) {
  if (key.empty() || key.front() == '.' || key.find_first_of("/\\") != std::string::npos)
    throw InputError(fmt::format("map key '{}' is not a plain file name", key));
}

}  // namespace

void hash_record(Fnv1a64& split_hash, std::string_view record) {
  std::string prefix;
  binary::Writer(prefix).u32(static_cast<std::uint32_t>(record.size()));
  split_hash.update(prefix);
  split_hash.update(record);
}

void ContentHasher::add_split(std::string_view name, std::uint64_t samples, std::uint64_t split_hash) {
  binary::Writer w(bytes_);
  w.str(name);
  w.u64(samples);
  w.u64(split_hash);
}

bool valid_split_name(std::string_view name) {
  if (name.empty() || name.size() > 64 || name == kMapsDir) return false;
  for (const char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
}

void DatasetBuildOptions::validate() const {
  if (unit_count == 0) throw ConfigError("dataset build: unit_count must be >= 1");
  window.validate();
  for (const auto& [key, value] : parameters)
    if (key.empty()) throw ConfigError("dataset build: empty parameter name");
}

const SplitEntry* Manifest::find_split(std::string_view name) const {
  for (const SplitEntry& s : splits)
    if (s.name == name) return &s;
  return nullptr;
}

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
  const json requested = {
      {"format", "actseq-dataset-build"}, {"version", kDatasetFormatVersion}, {"build", build_to_json(options_)}};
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
    write_file_atomically(build_file, dump(requested));
  }
  fs::remove(root_ / kManifestFile, ec);  // from now on the folder is a build in progress
  remove_stale_temp_files(root_);
  remove_stale_temp_files(root_ / kMapsDir);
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
      if (entry.is_regular_file() && !temp_file_owner(entry.path().filename().string()))
        map_keys.insert(entry.path().filename().string());
  for (const std::string& key : map_keys) {
    const FileChecksum c = checksum_file(root_ / kMapsDir / key);
    manifest.maps.push_back({key, c.bytes, c.checksum});
  }

  struct SplitBuild {
    std::vector<std::tuple<std::uint32_t, RecordLocation, WeightClass>> entries;
    Fnv1a64 hash;
  };
  std::vector<SplitBuild> split_builds;
  std::unordered_map<std::string, std::size_t> split_of_scene;
  std::unordered_set<std::string> ids;

  for (const auto& shard_entry : shards) {
    const auto unit = shard_entry.first;
    const auto& path = shard_entry.second;  // plain variables: clang 14 cannot capture structured bindings
    const std::string split = path.parent_path().filename().string();
    const SplitEntry* known = manifest.find_split(split);
    if (!known) {
      manifest.splits.push_back({split, 0, 0, {}});
      split_builds.emplace_back();
    }
    const std::size_t split_index =
        known ? static_cast<std::size_t>(known - manifest.splits.data()) : manifest.splits.size() - 1;
    SplitBuild& build = split_builds[split_index];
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
      build.entries.emplace_back(shard_ordinal, location, weight_class(sample.future_labels));
      hash_record(build.hash, record);
    });
    if (info.unit != unit || info.split != split)
      throw InputError(path.string(), std::nullopt, fmt::format("holds unit {} of split '{}'", info.unit, info.split));

    SplitEntry& entry = manifest.splits[split_index];
    entry.samples += info.sample_count;
    for (const auto& [reason, count] : info.excluded) entry.excluded[reason] += count;
    manifest.shards.push_back({BuildUnit{unit}, split, split + "/" + path.filename().string(), info.sample_count,
                               info.size_bytes, info.checksum, info.excluded});
  }
  for (std::size_t s = 0; s < manifest.splits.size(); ++s) manifest.splits[s].hash = split_builds[s].hash.value();
  ContentHasher content;
  for (const SplitEntry& s : manifest.splits) content.add_split(s.name, s.samples, s.hash);
  manifest.content_hash = content.value();

  std::string index;
  binary::Writer w(index);
  w.raw(kIndexMagic);
  w.u32(kIndexVersion);
  w.u32(static_cast<std::uint32_t>(manifest.splits.size()));
  for (std::size_t s = 0; s < manifest.splits.size(); ++s) {
    w.str(manifest.splits[s].name);
    w.u64(split_builds[s].entries.size());
    for (const auto& [shard, location, weight] : split_builds[s].entries) {
      w.u32(shard);
      w.u64(location.offset);
      w.u32(location.length);
      w.u64(location.hash);
      w.u8(static_cast<std::uint8_t>(weight));
    }
  }
  w.u64(fnv1a64(index));
  manifest.index_bytes = index.size();
  manifest.index_checksum = fnv1a64(index);
  write_file_atomically(root_ / kIndexFile, index);
  write_file_atomically(root_ / kManifestFile, dump(manifest_to_json(manifest)));
  return manifest;
}

// ---------------------------------------------------------------------------------------------------------------
// DatasetReader

DatasetReader::DatasetReader(fs::path root) : root_(std::move(root)) {
  const fs::path manifest_path = root_ / kManifestFile;
  if (!fs::exists(manifest_path))
    throw InputError(manifest_path.string(), std::nullopt,
                     fs::exists(root_ / kBuildFile) ? "missing: the build in this folder was not finalized"
                                                    : "missing: not an actseq dataset folder");
  try {
    const json j = json::parse(read_file(manifest_path));
    if (j.value("format", "") != "actseq-dataset")
      throw InputError(manifest_path.string(), std::nullopt, "not an actseq dataset manifest");
    const std::uint32_t version = j.at("version").get<std::uint32_t>();
    if (version != kDatasetFormatVersion)
      throw InputError(manifest_path.string(), std::nullopt,
                       fmt::format("dataset format version {}, expected {}", version, kDatasetFormatVersion));
    manifest_ = manifest_from_json(j, manifest_path.string());
  } catch (const json::exception& e) {
    throw InputError(manifest_path.string(), std::nullopt, e.what());
  }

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
  if (!problems.empty()) throw InputError(root_.string() + ": " + describe(problems));

  const fs::path index_path = root_ / kIndexFile;
  const std::string index = read_file(index_path);
  const std::string source = index_path.string();
  if (index.size() != manifest_.index_bytes || fnv1a64(index) != manifest_.index_checksum)
    throw InputError(source, std::nullopt, "bad checksum (does not match the manifest)");
  binary::Reader r(index, source);
  if (r.take(kIndexMagic.size(), "magic") != kIndexMagic)
    throw InputError(source, std::nullopt, "not an actseq index (bad magic)");
  const std::uint32_t version = r.u32("version");
  if (version != kIndexVersion)
    throw InputError(source, std::nullopt, fmt::format("index format version {}, expected {}", version, kIndexVersion));
  const std::uint32_t split_count = r.u32("split count");
  for (std::uint32_t s = 0; s < split_count; ++s) {
    const std::string name = r.str("split name");
    const std::uint64_t count = r.u64("sample count");
    if (count > r.remaining() / 25) throw InputError(source, std::nullopt, "bad sample count");
    std::vector<IndexEntry>& entries = index_[name];
    entries.resize(count);
    for (IndexEntry& e : entries) {
      e.shard = r.u32("shard");
      e.location.offset = r.u64("offset");
      e.location.length = r.u32("length");
      e.location.hash = r.u64("hash");
      const std::uint8_t weight = r.u8("weight class");
      if (weight > static_cast<std::uint8_t>(WeightClass::lane_change) || e.shard >= manifest_.shards.size())
        throw InputError(source, std::nullopt, "bad index entry");
      e.weight_class = static_cast<WeightClass>(weight);
    }
    const SplitEntry* split = manifest_.find_split(name);
    if (!split || split->samples != count)
      throw InputError(source, std::nullopt, fmt::format("split '{}' does not match the manifest", name));
  }
  if (index_.size() != manifest_.splits.size())
    throw InputError(source, std::nullopt, "splits do not match the manifest");
}

std::vector<std::string> DatasetReader::splits() const {
  std::vector<std::string> names;
  for (const SplitEntry& s : manifest_.splits) names.push_back(s.name);
  return names;
}

bool DatasetReader::has_split(std::string_view split) const { return index_.find(split) != index_.end(); }

const std::vector<DatasetReader::IndexEntry>& DatasetReader::entries(std::string_view split) const {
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
    if (checksum_file(root_ / kMapsDir / m.key).checksum != m.checksum)
      problems.push_back(fmt::format("map {}: bad checksum (does not match the manifest)", m.key));
  if (!problems.empty()) throw InputError(root_.string() + ": " + describe(problems));
}

}  // namespace actseq::data
