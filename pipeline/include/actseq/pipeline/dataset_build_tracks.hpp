// Dataset build from track CSV files (a user's own logs, Argoverse 2 logs converted to CSV, `sim run` recordings)
// on a map of any format the readers know: every track (or the AGENT) labeled by the labeler in the same 5 s windows
// as the other builds; deterministic, resumable, one shard per file.
//
// Inputs: CSV files in the Argoverse 1 forecasting format (data/argoverse_csv.hpp: TIMESTAMP,TRACK_ID,OBJECT_TYPE,
// X,Y,CITY_NAME; TIMESTAMP in seconds, X/Y in the map's frame), of any length. File names must differ: a file's name
// is its scene in the dataset. The map is one file (every CSV uses it) or a folder of map files (*.xml, *.json),
// each read by map::read_map (format from the content: SUMO .net.xml, Argoverse 1 vector-map XML, Argoverse 2 log
// map JSON). In a folder, a CSV takes the map whose name's log id is the CSV's stem ("run7.csv" -> "run7.net.xml";
// "<log>.csv" -> "log_map_archive_<log>____PIT_city_1.json"), else the only map of its CITY_NAME (Argoverse names:
// "pruned_argoverse_PIT_1_vector_map.xml"); anything else is a ConfigError naming the file.
//
// Units and splits: the files in input_file_order (the order given does not matter), one unit each, unit u = the
// u-th file; its split is SplitPattern::split_of_run(u) (8,1,1: files 0-7 train, 8 val, 9 test, 10-17 train, ...)
// or, with `only_split`, that one split for every file. A malformed CSV row stops the build with an InputError
// naming file and line; the shards built before it are kept, so the corrected rerun resumes. build.json records the
// file names; OUT/.inputs/ each built file's size, so a file changed after its shard was written is built again.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/data/dataset_stats.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/pipeline/dataset_build.hpp"

namespace actseq::pipeline {

struct TracksBuildOptions {
  std::vector<std::filesystem::path> tracks;  // CSV files (any order: they are sorted)
  std::filesystem::path map;                  // a map file, or a folder of them
  std::filesystem::path out;                  // dataset folder (created or resumed; locked while the build runs)
  labeler::AgentSelection agents = labeler::AgentSelection::all;
  SplitPattern split;
  std::string only_split;  // non-empty: every file into this split (data::valid_split_name)
  SampleParams sample;
  unsigned threads = 0;  // 0: all cores

  void validate() const;  // throws ConfigError
};

struct TracksBuildReport {
  data::Manifest manifest;
  std::map<std::string, std::uint64_t> files_per_split;
  std::map<std::string, std::string> map_formats;  // map file name -> map::to_string(format), the maps used
  std::uint32_t units = 0;
  std::uint32_t units_built = 0;      // in this session (the rest were already there)
  std::uint32_t files_changed = 0;    // files changed since their shard was written: built again
  std::uint64_t tracks_read = 0;      // in this session
  std::uint64_t samples_written = 0;  // in this session
  double seconds = 0;
};

// Throws ConfigError for bad options, a map folder without maps, a CSV without a map, two CSV files of one name or a
// resumed build with other options (DatasetWriter); InputError (file, line) for a malformed CSV or map file.
// Progress: once per file labeled, `stage` "label".
TracksBuildReport build_tracks_dataset(const TracksBuildOptions& options, const BuildProgressCallback& progress = {});

struct TracksBuildSession {
  TracksBuildReport build;
  data::DatasetStats stats;
};

// build_tracks_dataset under the folder lock, then OUT/build_report.json and OUT/stats/; a failed first attempt that
// wrote no shard leaves no folder.
TracksBuildSession run_tracks_build(const TracksBuildOptions& options, const BuildProgressCallback& progress = {});

}  // namespace actseq::pipeline
