// Dataset build from an Argoverse 1 forecasting folder: read CSV, label the focal agent (or every vehicle) in its
// 5 s window, write shards; parallel over fixed chunks of files, deterministic and resumable.
//
// Input layout: ROOT/train/data/*.csv, ROOT/val/data/*.csv (5 s files: 20 observed + 30 future steps),
// ROOT/test_obs/data/*.csv (2 s files: no future to label; counted and not used). MAPDIR holds the vector maps
// `pruned_argoverse_<CITY>_<ID>_vector_map.xml`, matched to each file's CITY_NAME.
//
// Units: the files of each split in sorted order (numeric names by value: 2.csv before 10.csv), cut into chunks
// of `files_per_unit`; train chunks first, then val. Unit u's shard depends on its files only, so the dataset is
// byte-identical for any thread count and after any interruption (a rerun builds the missing units only).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/pipeline/dataset_build.hpp"

namespace actseq::pipeline {

struct ArgoverseBuildOptions {
  std::filesystem::path root;      // Argoverse layout (see above)
  std::filesystem::path maps_dir;  // vector-map XML files
  std::filesystem::path out;       // dataset folder (created or resumed)
  labeler::AgentSelection agents = labeler::AgentSelection::focal;
  SampleParams sample;
  std::size_t files_per_unit = 1000;
  unsigned threads = 0;  // 0: all cores

  void validate() const;  // throws ConfigError
};

struct ArgoverseBuildReport {
  data::Manifest manifest;
  std::map<std::string, std::uint64_t> files_per_split;  // train, val (used)
  std::uint64_t test_obs_files = 0;                      // 2 s files, not used
  std::uint32_t units = 0;
  std::uint32_t units_built = 0;         // in this session (the rest were already there)
  std::uint64_t files_read = 0;          // in this session
  std::uint64_t samples_written = 0;     // in this session
  std::vector<std::string> file_errors;  // unreadable CSV files met in this session (also counted as excluded)
  double seconds = 0;
};

// Throws ConfigError for a bad layout, no maps, a CITY_NAME without a map or a resumed build with other options
// (DatasetWriter); a CSV file that cannot be parsed is excluded as "unreadable CSV file" and listed, so a
// 245,000-file build does not stop on one bad file. Progress: once per file read, `stage` "label".
ArgoverseBuildReport build_argoverse_dataset(const ArgoverseBuildOptions& options,
                                             const BuildProgressCallback& progress = {});

// The files of one split folder (ROOT/<split>/data/*.csv) in unit order.
std::vector<std::filesystem::path> list_argoverse_files(const std::filesystem::path& split_data_dir);

}  // namespace actseq::pipeline
