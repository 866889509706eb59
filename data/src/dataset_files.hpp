// The dataset folder's file names and formats (manifest, index, checksums), shared by its writer and reader (private).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/data/dataset.hpp"

namespace actseq::data::detail {

inline constexpr const char* kBuildFile = "build.json";
inline constexpr const char* kManifestFile = "manifest.json";
inline constexpr const char* kIndexFile = "index.bin";
inline constexpr const char* kMapsDir = "maps";
inline constexpr const char* kSignalsDir = "signals";
// OUT/signals/<map key>.csv
std::string signals_file_name(const std::string& map_key);

// build.json's "build" object and the manifest's.
nlohmann::json build_to_json(const DatasetBuildOptions& options);
nlohmann::json manifest_to_json(const Manifest& manifest);
// Parses manifest.json; InputError naming `source` for bad JSON, another format or another format version.
Manifest parse_manifest(const std::string& text, const std::string& source);
// Indented JSON with a final newline, as every JSON file of the folder is written.
std::string dump(const nlohmann::json& j);

// index.bin for the manifest's splits: entries[s] are the samples of manifest.splits[s], in order.
std::string encode_index(const std::vector<SplitEntry>& splits, const std::vector<std::vector<IndexEntry>>& entries);
using SplitIndex = std::map<std::string, std::vector<IndexEntry>, std::less<>>;
// Parses index.bin and checks it against the manifest (checksum, splits, sample counts, shard ordinals).
SplitIndex decode_index(const std::string& index, const std::string& source, const Manifest& manifest);

struct FileChecksum {
  std::uint64_t bytes = 0;
  std::uint64_t checksum = 0;
};
FileChecksum checksum_file(const std::filesystem::path& path);

// One problem as it is, several as "N problems: a; b".
std::string describe(const std::vector<std::string>& problems);

}  // namespace actseq::data::detail
