// Dataset statistics (the paper's Table I: per split, samples and share of future steps per action; plus the
// labelable fraction of candidate windows and why the rest were excluded) and the golden regression check.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/dataset.hpp"

namespace actseq::data {

struct SplitStats {
  std::string split;
  std::uint64_t samples = 0;
  std::array<std::uint64_t, action_count> future_steps{};  // future steps labeled with each action (Action order)
  WindowCounts excluded;   // candidate windows that are not samples, by reason (not in the label table)
  std::uint64_t hash = 0;  // split hash of the records (dataset.hpp)

  std::uint64_t total_future_steps() const;
  std::uint64_t excluded_windows() const;
  std::uint64_t windows() const { return samples + excluded_windows(); }
  double labelable_fraction() const;  // samples / windows; 0 when there are no windows
  double share(Action action) const;  // of all future steps; 0 when there are none
  bool operator==(const SplitStats&) const = default;
};

struct DatasetStats {
  std::vector<SplitStats> splits;  // manifest order
  std::uint64_t content_hash = 0;
  const SplitStats* find(std::string_view split) const;
  bool operator==(const DatasetStats&) const = default;
};

// Reads every sample once (streaming, records verified against the index) and recomputes the hashes.
DatasetStats compute_stats(const DatasetReader& dataset);

// Markdown: the label table (shares to 0.1 %, as the paper) and the window table with exclusion reasons.
std::string format_stats_markdown(const DatasetStats& stats);
// CSV "split,samples,future_steps,c_percent,tl_percent,tr_percent,ll_percent,lr_percent" (3 decimals).
std::string format_label_csv(const DatasetStats& stats);
// CSV "split,outcome,windows,percent_of_windows": outcome "labelable" or an exclusion reason.
std::string format_windows_csv(const DatasetStats& stats);
// Writes label_distribution.md, label_distribution.csv and windows.csv into `dir` (atomically).
void write_stats(const DatasetStats& stats, const std::filesystem::path& dir);

// Golden file: JSON with the exact counts and hashes of DatasetStats.
std::string format_golden(const DatasetStats& stats);
DatasetStats parse_golden(std::string_view text, const std::string& source);  // InputError naming `source`
DatasetStats read_golden(const std::filesystem::path& path);

// One line per difference, empty when equal: a missing or extra split, sample counts, each action's share
// (with the counts behind it), each exclusion reason, split hashes and the content hash.
std::vector<std::string> golden_differences(const DatasetStats& expected, const DatasetStats& actual);

// `actseq dataset stats`: every shard and map verified against its checksum (a damaged one is refused, not
// counted), the statistics computed and written into `dir` (write_stats).
DatasetStats write_verified_stats(const std::filesystem::path& dataset, const std::filesystem::path& dir);

// `actseq dataset check`: the dataset verified and counted, then compared with the golden file (its differences,
// golden_differences), or with `write` the golden file written instead (atomically; never inside the dataset).
struct GoldenCheck {
  std::uint64_t content_hash = 0;
  std::vector<std::string> differences;  // empty when it matches, or when the golden file was written
};
GoldenCheck check_golden(const std::filesystem::path& dataset, const std::filesystem::path& golden, bool write);

}  // namespace actseq::data
