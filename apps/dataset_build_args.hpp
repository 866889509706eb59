// What the two `actseq dataset build` commands share (the light one builds from Argoverse files, actseq-sim's adds
// --sumo): the common arguments and their options, the path checks, the progress line and the Argoverse build.
#pragma once

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "actseq/core/io_paths.hpp"
#include "actseq/pipeline/build_report.hpp"
#include "labeler_options.hpp"

namespace actseq::cli {

struct BuildArgs {
  std::string argoverse;
  std::vector<std::string> tracks;  // --tracks CSV..., with map, split, only_split
  bool sumo = false;
  std::string map;
  std::vector<std::uint32_t> split{8, 1, 1};
  const CLI::Option* split_option = nullptr;  // --tracks' --split (it has a default: given is told by its count)
  std::string only_split;
  std::string maps;
  std::string out;
  std::string agents;  // empty: the source's default (Argoverse: focal, --tracks: all)
  std::size_t files_per_unit = 1000;
  // --stride: added by add_tracks_options or by the SUMO build's own options; every source's windows use it.
  std::size_t stride_steps = 10;
  double radius_m = 50.0;
  LabelerParamOptions labeler;
  unsigned threads = 0;
  bool quiet = false;
};

// The options, in the order `dataset build --help` lists them; the SUMO build adds its own between them.
void add_argoverse_option(CLI::App& build, BuildArgs& args);  // --argoverse
void add_tracks_options(CLI::App& build, BuildArgs& args);    // --tracks, --map, --split, --one-split, --stride
void add_output_options(CLI::App& build, BuildArgs& args);    // --maps, --out, --agents, --chunk
void add_sample_options(CLI::App& build, BuildArgs& args);    // --radius, --config, --set
void add_threads_option(CLI::App& build, BuildArgs& args);    // --threads
void add_quiet_option(CLI::App& build, BuildArgs& args);      // --quiet
inline constexpr const char* kArgoverseBuildExample =
    "Examples:\n  actseq dataset build --argoverse ~/argoverse --maps ~/argoverse/map_files --out datasets/av1";
inline constexpr const char* kTracksBuildExample =
    "  actseq dataset build --tracks logs/*.csv --map city.net.xml --split 8,1,1 --out datasets/mine\n"
    "  actseq dataset build --tracks av2_csv/*.csv --map av2_maps/ --agents focal --one-split test --out datasets/av2";

// ConfigError unless exactly one of --argoverse, --tracks and --sumo is given.
void require_one_source(const BuildArgs& args);
// The inputs and the dataset folder: the dataset must not be written into (or over) what it is built from.
void add_input_paths(IoPaths& paths, const BuildArgs& args);
void add_output_path(IoPaths& paths, const BuildArgs& args);

// The labeler, window and neighbour parameters of every sample, validated.
pipeline::SampleParams sample_params(const BuildArgs& args);

// The build from --argoverse ROOT --maps MAPDIR, after the paths are checked: progress and report on stderr, the
// dataset's Table I on stdout.
void build_argoverse(const BuildArgs& args);
// The build from --tracks CSV... --map MAP, after the paths are checked; the same reports.
void build_tracks(const BuildArgs& args);

// One progress line on stderr at most once per second: done/total, rate, ETA (rewritten in place on a terminal).
class ProgressLine {
 public:
  ProgressLine(bool quiet, std::string unit) : quiet_(quiet), unit_(std::move(unit)), tty_(::isatty(2) == 1) {}
  ~ProgressLine() { finish(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void operator()(const pipeline::BuildProgress& p);
  void finish() {
    if (printed_ && tty_ && !quiet_) std::fputc('\n', stderr);
    printed_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_;
  std::string unit_;
  bool tty_;
  bool printed_ = false;
  std::string stage_;
  Clock::time_point last_{};
  std::optional<std::pair<Clock::time_point, std::uint64_t>> first_done_;
};

}  // namespace actseq::cli
