// actseq label: per-step action labels (c, tl, tr, ll, lr) of the tracks in an Argoverse CSV, on a lane graph.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/pipeline/label_plots.hpp"
#include "actseq/pipeline/label_recording.hpp"
#include "commands.hpp"
#include "labeler_options.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

namespace {

struct LabelOptions {
  std::string map_path;
  std::string tracks_path;
  std::string agents = "focal";
  LabelerParamOptions labeler;
  std::string out_path;
  std::string summary_path;
  std::string plot_dir;
  unsigned threads = 0;
  bool print_config = false;
};

void run_label(const LabelOptions& options) {
  const labeler::LabelerParams params = options.labeler.params();
  if (options.print_config) {
    std::cout << labeler::to_json(params).dump(2) << "\n";
    return;
  }
  const auto missing = [](const std::string& value, const char* flag) {
    if (value.empty()) throw ConfigError(fmt::format("{} is required (see actseq label --help)", flag));
  };
  missing(options.map_path, "--map");
  missing(options.tracks_path, "--tracks");
  missing(options.out_path, "--out");
  // Before any work: no output may replace an input (--out equal to --tracks) or another output.
  IoPaths()
      .input_file("--map", options.map_path)
      .input_file("--tracks", options.tracks_path)
      .input_file("--config", options.labeler.config_path)
      .output_file("--out", options.out_path)
      .output_file("--summary", options.summary_path)
      .output_folder("--plot", options.plot_dir, FolderWrite::files_into)
      .check();
  pipeline::LabelRecordingOptions run;
  run.map_path = options.map_path;
  run.tracks_path = options.tracks_path;
  run.labels_path = options.out_path;
  run.summary_path = options.summary_path;
  run.plot_dir = options.plot_dir;
  run.plot_track = pipeline::plot_track_labels;
  run.params = params;
  run.agents = options.agents == "all" ? labeler::AgentSelection::all : labeler::AgentSelection::focal;
  run.threads = options.threads;
  const pipeline::LabelRecordingReport report = pipeline::label_recording(run);

  fmt::print("labelled {} of {} track{} ({} steps) -> {}\n", report.labelable, report.tracks,
             report.tracks == 1 ? "" : "s", report.steps, options.out_path);
  if (!options.plot_dir.empty())
    fmt::print("{} plot{} -> {}\n", report.plots, report.plots == 1 ? "" : "s", options.plot_dir);
  for (const auto& track : report.not_labelable) fmt::print("  not labelable: {}: {}\n", track.track_id, track.reason);
  for (const auto& track : report.map_cut)
    fmt::print("  cut at the map's edge: {}: {}\n", track.track_id, track.detail);
}

}  // namespace

void register_label_command(CLI::App& command) {
  auto options = std::make_shared<LabelOptions>();
  CLI::App* cmd = &command;
  cmd->add_option("--map", options->map_path, "Lane graph: SUMO .net.xml, Argoverse 1 XML or Argoverse 2 JSON");
  cmd->add_option("--tracks", options->tracks_path,
                  "Argoverse 1 forecasting CSV (TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME)");
  cmd->add_option("--agents", options->agents,
                  "focal: the AGENT track only (an error if there is none); all: every track with >= 1 s of samples "
                  "(track.min_duration_s)")
      ->check(CLI::IsMember({"focal", "all"}))
      ->default_val("focal");
  add_labeler_param_options(*cmd, options->labeler);
  cmd->add_option(
      "--out", options->out_path,
      "labels CSV to write: TRACK_ID,TIMESTAMP,X,Y,VX,VY,LANE_ID,ACTION,CONFIDENCE, one row per step; X..VY "
      "smoothed; LANE_ID the assigned lane's id (kept on unlabelable tracks as a diagnostic); ACTION empty "
      "on unlabelable tracks and on the steps cut off a track with track.label_on_map_part; CONFIDENCE the posterior "
      "probability of the assigned lane (with its "
      "direct successors/predecessors)");
  cmd->add_option("--summary", options->summary_path,
                  "JSON Lines, one per track: {\"track_id\",\"labelable\",\"reason\",\"ordered\":[\"c\",\"ll\",\"c\"],"
                  "\"steps\"}, and \"map_cut\" on a track whose off-map start or end was cut");
  cmd->add_option("--plot", options->plot_dir,
                  "Folder for one PNG per track: lanes, raw and smoothed track, steps coloured by action, assigned "
                  "lanes highlighted");
  cmd->add_option("--threads", options->threads,
                  "Worker threads (0: all cores, at most 1024); the output does not depend on it")
      ->default_val(0)
      ->check(threads_range());
  cmd->add_flag("--print-config", options->print_config,
                "Print the effective parameters (defaults, --config, --set) as JSON and exit");
  cmd->footer(
      "Files are written atomically. Exit codes: 2 bad usage or parameter, 3 malformed input, 4 unknown id, 6 I/O.\n"
      "Examples:\n"
      "  actseq label --map pruned_argoverse_MIA_10316_vector_map.xml --tracks 1234.csv --out labels.csv\n"
      "  actseq label --map net.net.xml --tracks rec.csv --agents all --summary summary.jsonl --plot plots/ "
      "--out labels.csv\n"
      "  actseq label --print-config > labeler.json");
  cmd->callback([options] { run_label(*options); });
}

}  // namespace actseq::cli
