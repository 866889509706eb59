// The common half of `actseq dataset build`: options, path checks, progress line, the build from Argoverse files.
#include "dataset_build_args.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/data/dataset_stats.hpp"
#include "actseq/pipeline/dataset_build_argoverse.hpp"
#include "actseq/pipeline/dataset_build_tracks.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

void ProgressLine::operator()(const pipeline::BuildProgress& p) {
  if (quiet_) return;
  const auto now = Clock::now();
  if (printed_ && now - last_ < std::chrono::seconds(1) && p.stage == stage_) return;
  // The rate counts from the first report of this session; a count that went back (a new stage) restarts it.
  if (!first_done_ || p.done < first_done_->second) first_done_ = std::pair{now, p.done};
  last_ = now;
  stage_ = p.stage;
  const double elapsed_s = std::chrono::duration<double>(now - first_done_->first).count();
  const double rate = elapsed_s > 0.5 ? static_cast<double>(p.done - first_done_->second) / elapsed_s : 0.0;
  std::string eta = "-";
  if (rate > 0 && p.total > p.done) {
    const auto s = static_cast<long long>(static_cast<double>(p.total - p.done) / rate);
    eta = fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
  }
  const double percent = p.total ? 100.0 * static_cast<double>(p.done) / static_cast<double>(p.total) : 0.0;
  std::fprintf(stderr, "%sdataset build: %s: %llu/%llu %s (%.1f %%), %.0f %s/s, ETA %s, %llu samples written%s",
               tty_ ? "\r" : "", p.stage.c_str(), static_cast<unsigned long long>(p.done),
               static_cast<unsigned long long>(p.total), unit_.c_str(), percent, rate, unit_.c_str(), eta.c_str(),
               static_cast<unsigned long long>(p.samples), tty_ ? "\033[K" : "\n");
  printed_ = true;
}

void add_argoverse_option(CLI::App& build, BuildArgs& args) {
  build.add_option("--argoverse", args.argoverse, "Argoverse 1 forecasting root folder")->check(CLI::ExistingDirectory);
}

void add_tracks_options(CLI::App& build, BuildArgs& args) {
  build.add_option("--tracks", args.tracks, "Track CSV files (TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME)")
      ->check(CLI::ExistingFile);
  build
      .add_option("--map", args.map,
                  "--tracks: a map file (SUMO .net.xml, Argoverse 1 XML, Argoverse 2 JSON) or a folder of them")
      ->check(CLI::ExistingPath);
  args.split_option =
      build.add_option("--split", args.split, "--tracks: train,val,test files per repeating cycle (each 0 .. 1000)")
          ->delimiter(',')
          ->expected(3)
          ->capture_default_str()
          ->check(CLI::Range(std::uint32_t{0}, std::uint32_t{1000}));
  build.add_option("--one-split", args.only_split, "--tracks: every file into this split (e.g. test) instead");
  build.add_option("--stride", args.stride_steps, "--tracks: steps between window starts of one track (10 = 1 s)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000}));
}

void add_output_options(CLI::App& build, BuildArgs& args) {
  build
      .add_option("--maps", args.maps,
                  "Folder of Argoverse 1 vector maps (pruned_argoverse_<CITY>_<ID>_vector_map.xml)")
      ->check(CLI::ExistingDirectory);
  build.add_option("--out", args.out, "Dataset folder (created, or resumed with the same options)")->required();
  build
      .add_option("--agents", args.agents,
                  "focal: the AGENT only; all: every track (default: focal for --argoverse, all for --tracks)")
      ->check(CLI::IsMember({"focal", "all"}));
  build.add_option("--chunk", args.files_per_unit, "Argoverse: files per unit (shard)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
}

void add_sample_options(CLI::App& build, BuildArgs& args) {
  build.add_option("--radius", args.radius_m, "Other agents kept within this distance of the target at t0 (0 = all)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10000.0));
  add_labeler_param_options(build, args.labeler);
}

void add_threads_option(CLI::App& build, BuildArgs& args) {
  build.add_option("--threads", args.threads, "Labeling threads (0 = all cores, at most 1024)")
      ->capture_default_str()
      ->check(threads_range());
}

void add_quiet_option(CLI::App& build, BuildArgs& args) { build.add_flag("--quiet", args.quiet, "No progress line"); }

void require_one_source(const BuildArgs& args) {
  const int sources = int{!args.argoverse.empty()} + int{!args.tracks.empty()} + int{args.sumo};
  if (sources != 1)
    throw ConfigError(
        "give exactly one source: --argoverse ROOT, --tracks CSV... --map MAP or --sumo --scenario FILE...");
}

void add_input_paths(IoPaths& paths, const BuildArgs& args) {
  paths.input_folder("--argoverse", args.argoverse)
      .input_folder("--maps", args.maps)
      .input_file("--config", args.labeler.config_path);
  for (const std::string& file : args.tracks) paths.input_file("--tracks", file);
  if (std::filesystem::is_directory(args.map))
    paths.input_folder("--map", args.map);
  else
    paths.input_file("--map", args.map);
}

void add_output_path(IoPaths& paths, const BuildArgs& args) {
  paths.output_folder("--out", args.out, FolderWrite::files_into);
}

pipeline::SampleParams sample_params(const BuildArgs& args) {
  pipeline::SampleParams p;
  p.window.stride_steps = args.stride_steps;
  p.neighbour_radius_m = args.radius_m;
  p.labeler = args.labeler.params();
  p.validate();
  return p;
}

void build_argoverse(const BuildArgs& args) {
  if (args.maps.empty()) throw ConfigError("--argoverse needs --maps MAPDIR (the vector-map XML files)");
  if (!args.map.empty()) throw ConfigError("--map is for --tracks; --argoverse takes --maps MAPDIR");
  // --argoverse keeps its train/val/test folders: a split option would be ignored silently.
  if (args.split_option != nullptr && args.split_option->count() > 0)
    throw ConfigError("--split is for --tracks; --argoverse keeps the split of its folders");
  if (!args.only_split.empty())
    throw ConfigError("--one-split is for --tracks; --argoverse keeps the split of its folders");
  pipeline::ArgoverseBuildOptions options;
  options.root = args.argoverse;
  options.maps_dir = args.maps;
  options.out = args.out;
  options.agents = args.agents == "all" ? labeler::AgentSelection::all : labeler::AgentSelection::focal;
  options.sample = sample_params(args);
  options.files_per_unit = args.files_per_unit;
  options.threads = args.threads;
  ProgressLine line(args.quiet, "files");
  const pipeline::ArgoverseBuildSession session =
      pipeline::run_argoverse_build(options, [&](const pipeline::BuildProgress& p) { line(p); });
  line.finish();
  const pipeline::ArgoverseBuildReport& report = session.build;
  for (const std::string& e : report.file_errors) std::fprintf(stderr, "dataset build: skipped %s\n", e.c_str());
  std::fprintf(
      stderr,
      "dataset build: %u units (%u built now), %llu files read in %.1f s (%.0f files/s), %llu samples written; "
      "%llu test_obs files not used (2 s, no future to label)\n",
      report.units, report.units_built, static_cast<unsigned long long>(report.files_read), report.seconds,
      report.seconds > 0 ? static_cast<double>(report.files_read) / report.seconds : 0.0,
      static_cast<unsigned long long>(report.samples_written), static_cast<unsigned long long>(report.test_obs_files));
  fmt::print("{}", data::format_stats_markdown(session.stats));
}

void build_tracks(const BuildArgs& args) {
  if (args.map.empty()) throw ConfigError("--tracks needs --map MAP (a map file or a folder of them)");
  if (!args.maps.empty()) throw ConfigError("--maps is for --argoverse; --tracks takes --map MAP (a file or folder)");
  if (args.split.size() != 3) throw ConfigError("--split takes three file counts: train,val,test (e.g. 8,1,1)");
  pipeline::TracksBuildOptions options;
  for (const std::string& file : args.tracks) options.tracks.emplace_back(file);
  options.map = args.map;
  options.out = args.out;
  options.agents = args.agents == "focal" ? labeler::AgentSelection::focal : labeler::AgentSelection::all;
  options.split = {args.split[0], args.split[1], args.split[2]};
  options.only_split = args.only_split;
  options.sample = sample_params(args);
  options.threads = args.threads;
  ProgressLine line(args.quiet, "files");
  const pipeline::TracksBuildSession session =
      pipeline::run_tracks_build(options, [&](const pipeline::BuildProgress& p) { line(p); });
  line.finish();
  const pipeline::TracksBuildReport& report = session.build;
  for (const auto& [file, format] : report.map_formats)
    std::fprintf(stderr, "dataset build: map %s read as %s\n", file.c_str(), format.c_str());
  std::string splits;
  for (const auto& [split, files] : report.files_per_split)
    splits += fmt::format("{}{} {}", splits.empty() ? "" : ", ", files, split);
  std::fprintf(stderr,
               "dataset build: %u files (%s), %u built now: %llu tracks read in %.1f s, %llu samples written "
               "(%.0f samples/s)\n",
               report.units, splits.c_str(), report.units_built, static_cast<unsigned long long>(report.tracks_read),
               report.seconds, static_cast<unsigned long long>(report.samples_written),
               report.seconds > 0 ? static_cast<double>(report.samples_written) / report.seconds : 0.0);
  fmt::print("{}", data::format_stats_markdown(session.stats));
}

}  // namespace actseq::cli
