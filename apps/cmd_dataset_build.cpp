// actseq dataset build: the command, its common options and the build from Argoverse files (no SUMO needed); the
// --sumo half lives in cmd_dataset_build_sumo.cpp.
#include "cmd_dataset_build.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/data/dataset_stats.hpp"
#include "actseq/pipeline/build_report.hpp"
#include "commands.hpp"
#include "labeler_options.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

namespace fs = std::filesystem;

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

pipeline::SampleParams sample_params(const BuildArgs& args) {
  pipeline::SampleParams p;
  p.window.stride_steps = args.stride_steps;
  p.neighbour_radius_m = args.radius_m;
  p.labeler = args.labeler.params();
  p.validate();
  return p;
}

namespace {

#ifndef ACTSEQ_HAVE_PIPELINE_SIM
constexpr const char* kNoSumoHarness =
    "this actseq was built without the SUMO harness (ACTSEQ_WITH_SUMO=OFF): dataset build --sumo is not "
    "available; build from Argoverse files with --argoverse ROOT --maps MAPDIR";
#endif

void build_argoverse(const BuildArgs& args) {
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

// Before any work: the dataset must not be written into (or over) what it is built from.
void check_build_paths(const BuildArgs& args) {
  IoPaths paths;
  paths.input_folder("--argoverse", args.argoverse)
      .input_folder("--maps", args.maps)
      .input_file("--config", args.labeler.config_path);
#ifdef ACTSEQ_HAVE_PIPELINE_SIM
  add_sumo_input_paths(paths, *args.sumo_args);
#endif
  paths.output_folder("--out", args.out, FolderWrite::files_into);
#ifdef ACTSEQ_HAVE_PIPELINE_SIM
  add_sumo_output_paths(paths, *args.sumo_args);
#endif
  paths.check();
}

void run_build_from(const BuildArgs& args) {
  if (!args.argoverse.empty()) {
    if (args.maps.empty()) throw ConfigError("--argoverse needs --maps MAPDIR (the vector-map XML files)");
    build_argoverse(args);
  } else {
#ifdef ACTSEQ_HAVE_PIPELINE_SIM
    build_sumo(args);
#else
    throw ConfigError(kNoSumoHarness);  // not reached: --sumo stops the parse
#endif
  }
}

void run_build(const BuildArgs& args) {
  if (args.argoverse.empty() == !args.sumo)
    throw ConfigError("give exactly one source: --argoverse ROOT or --sumo --scenario FILE...");
  check_build_paths(args);
  run_build_from(args);
}

}  // namespace

void register_dataset_build_commands(CLI::App& app) {
  CLI::App* dataset = app.get_subcommand("dataset");
  auto args = std::make_shared<BuildArgs>();
  CLI::App* build = dataset->add_subcommand(
      "build",
      "Build a dataset folder of labeled 5 s windows (samples in shards, maps, index, manifest).\n"
      "  --argoverse ROOT --maps MAPDIR: Argoverse 1 forecasting layout (ROOT/train/data/*.csv, val/data/*.csv;\n"
      "    test_obs is counted, not used: 2 s files have no future to label). Labels the focal AGENT (or every\n"
      "    track with --agents all) of each file; maps matched to CITY_NAME. Parallel over chunks of files.\n"
      "  --sumo --scenario FILE... --samples N: simulates run r of every scenario with seed S + r (parallel\n"
      "    processes), splits by run (--split train,val,test runs per cycle), labels the noisy recordings per\n"
      "    vehicle every --stride steps, applies the mining rule and stores SUMO's truth labels beside the\n"
#ifdef ACTSEQ_HAVE_PIPELINE_SIM
      "    labeler's; stops at the first cycle end with N train samples.\n"
#else
      "    labeler's; stops at the first cycle end with N train samples. Run by actseq-sim (ACTSEQ_WITH_SUMO=ON):\n"
      "    `actseq dataset build --sumo --help` lists its options.\n"
#endif
      "Windows that are not labelable are counted by reason (`actseq dataset stats`). Deterministic: the same\n"
      "options give the same bytes for any --threads / --jobs; a killed build resumes where it stopped.\n"
      "Writes OUT/stats/ (Table I), OUT/build_report.json (time, peak memory, load) and, for SUMO, OUT/mining.md.");
  build->add_option("--argoverse", args->argoverse, "Argoverse 1 forecasting root folder")
      ->check(CLI::ExistingDirectory);
#ifdef ACTSEQ_HAVE_PIPELINE_SIM
  args->sumo_args = make_sumo_build_args();
  build->add_flag("--sumo", args->sumo, "Build from SUMO simulations");
#else
  // actseq hands --sumo over to actseq-sim before parsing (handover.hpp); this says why if it ever gets here.
  build->add_flag_callback(
      "--sumo", [] { throw ConfigError(kNoSumoHarness); }, "Build from SUMO simulations (run by actseq-sim)");
#endif
  build
      ->add_option("--maps", args->maps,
                   "Folder of Argoverse 1 vector maps (pruned_argoverse_<CITY>_<ID>_vector_map.xml)")
      ->check(CLI::ExistingDirectory);
  build->add_option("--out", args->out, "Dataset folder (created, or resumed with the same options)")->required();
  build->add_option("--agents", args->agents, "Argoverse: label the focal AGENT or every track")
      ->check(CLI::IsMember({"focal", "all"}))
      ->capture_default_str();
  build->add_option("--chunk", args->files_per_unit, "Argoverse: files per unit (shard)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
#ifdef ACTSEQ_HAVE_PIPELINE_SIM
  add_sumo_sampling_options(*build, *args);
#endif
  build->add_option("--radius", args->radius_m, "Other agents kept within this distance of the target at t0 (0 = all)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10000.0));
  add_labeler_param_options(*build, args->labeler);
#ifdef ACTSEQ_HAVE_PIPELINE_SIM
  add_sumo_jobs_option(*build, *args->sumo_args);
#endif
  build->add_option("--threads", args->threads, "Labeling threads (0 = all cores, at most 1024)")
      ->capture_default_str()
      ->check(threads_range());
#ifdef ACTSEQ_HAVE_PIPELINE_SIM
  add_sumo_work_options(*build, *args->sumo_args);
#endif
  build->add_flag("--quiet", args->quiet, "No progress line");
  build->footer(
      "Examples:\n"
      "  actseq dataset build --argoverse ~/argoverse --maps ~/argoverse/map_files --out datasets/av1"
#ifdef ACTSEQ_HAVE_PIPELINE_SIM
      "\n  actseq dataset build --sumo --scenario scenarios/grid_town.json scenarios/arterial.json --samples 200000 "
      "--out datasets/sumo"
#endif
  );
  build->callback([args] { run_build(*args); });
}

}  // namespace actseq::cli
