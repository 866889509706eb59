// The dataset folder's formats: hash rules, split names, manifest.json, index.bin and file checksums.
#include <fmt/format.h>

#include <charconv>
#include <fstream>

#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"
#include "binary_io.hpp"
#include "dataset_files.hpp"

namespace actseq::data {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::string_view kIndexMagic = "ACTINDEX";
constexpr std::uint32_t kIndexVersion = 1;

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
  if (j.contains("signals"))  // datasets before signal records have none
    for (const json& e : j.at("signals"))
      m.signals.push_back({e.at("map").get<std::string>(), e.at("bytes").get<std::uint64_t>(),
                           hash_from_json(e.at("checksum"), source)});
  m.index_bytes = j.at("index").at("bytes").get<std::uint64_t>();
  m.index_checksum = hash_from_json(j.at("index").at("checksum"), source);
  m.content_hash = hash_from_json(j.at("content_hash"), source);
  return m;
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
  if (name.empty() || name.size() > 64 || name == detail::kMapsDir || name == detail::kSignalsDir) return false;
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

namespace detail {

json build_to_json(const DatasetBuildOptions& o) {
  return {{"unit_count", o.unit_count}, {"window", window_to_json(o.window)}, {"parameters", o.parameters}};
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
  json out = {{"format", "actseq-dataset"},
              {"version", m.version},
              {"build", build_to_json(m.build)},
              {"splits", splits},
              {"shards", shards},
              {"maps", maps},
              {"index", {{"file", kIndexFile}, {"bytes", m.index_bytes}, {"checksum", to_hex(m.index_checksum)}}},
              {"content_hash", to_hex(m.content_hash)}};
  if (!m.signals.empty()) {  // absent otherwise: the manifest of a dataset without signals is the one before them
    json signals = json::array();
    for (const SignalEntry& e : m.signals)
      signals.push_back({{"map", e.map_key},
                         {"file", std::string(kSignalsDir) + "/" + signals_file_name(e.map_key)},
                         {"bytes", e.bytes},
                         {"checksum", to_hex(e.checksum)}});
    out["signals"] = signals;
  }
  return out;
}

std::string signals_file_name(const std::string& map_key) { return map_key + ".csv"; }

Manifest parse_manifest(const std::string& text, const std::string& source) {
  try {
    const json j = json::parse(text);
    if (j.value("format", "") != "actseq-dataset")
      throw InputError(source, std::nullopt, "not an actseq dataset manifest");
    const std::uint32_t version = j.at("version").get<std::uint32_t>();
    if (version != kDatasetFormatVersion)
      throw InputError(source, std::nullopt,
                       fmt::format("dataset format version {}, expected {}", version, kDatasetFormatVersion));
    return manifest_from_json(j, source);
  } catch (const json::exception& e) {
    throw InputError(source, std::nullopt, e.what());
  }
}

std::string dump(const json& j) { return j.dump(2) + "\n"; }

std::string encode_index(const std::vector<SplitEntry>& splits, const std::vector<std::vector<IndexEntry>>& entries) {
  std::string index;
  binary::Writer w(index);
  w.raw(kIndexMagic);
  w.u32(kIndexVersion);
  w.u32(static_cast<std::uint32_t>(splits.size()));
  for (std::size_t s = 0; s < splits.size(); ++s) {
    w.str(splits[s].name);
    w.u64(entries[s].size());
    for (const IndexEntry& e : entries[s]) {
      w.u32(e.shard);
      w.u64(e.location.offset);
      w.u32(e.location.length);
      w.u64(e.location.hash);
      w.u8(static_cast<std::uint8_t>(e.weight_class));
    }
  }
  w.u64(fnv1a64(index));
  return index;
}

SplitIndex decode_index(const std::string& index, const std::string& source, const Manifest& manifest) {
  if (index.size() != manifest.index_bytes || fnv1a64(index) != manifest.index_checksum)
    throw InputError(source, std::nullopt, "bad checksum (does not match the manifest)");
  SplitIndex splits;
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
    std::vector<IndexEntry>& entries = splits[name];
    entries.resize(count);
    for (IndexEntry& e : entries) {
      e.shard = r.u32("shard");
      e.location.offset = r.u64("offset");
      e.location.length = r.u32("length");
      e.location.hash = r.u64("hash");
      const std::uint8_t weight = r.u8("weight class");
      if (weight > static_cast<std::uint8_t>(WeightClass::lane_change) || e.shard >= manifest.shards.size())
        throw InputError(source, std::nullopt, "bad index entry");
      e.weight_class = static_cast<WeightClass>(weight);
    }
    const SplitEntry* split = manifest.find_split(name);
    if (!split || split->samples != count)
      throw InputError(source, std::nullopt, fmt::format("split '{}' does not match the manifest", name));
  }
  if (splits.size() != manifest.splits.size())
    throw InputError(source, std::nullopt, "splits do not match the manifest");
  return splits;
}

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

}  // namespace detail

}  // namespace actseq::data
