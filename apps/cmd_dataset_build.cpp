// actseq dataset build (Argoverse layout or SUMO) and actseq sim export-argoverse: dataset creation.
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/core/staged_outputs.hpp"
#include "actseq/data/dataset_stats.hpp"
#include "actseq/pipeline/argoverse_export.hpp"
#include "actseq/pipeline/build_report.hpp"
#include "actseq/pipeline/build_report_sumo.hpp"
#include "commands.hpp"
#include "labeler_options.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

namespace {

namespace fs = std::filesystem;

struct BuildArgs {
  std::string argoverse;
  bool sumo = false;
  std::string maps;
  std::string out;
  std::string agents = "focal";
  std::size_t files_per_unit = 1000;
  std::vector<std::string> scenarios;
  std::uint64_t samples = 0;
  std::uint64_t seed = 1;
  std::vector<std::uint32_t> split{8, 1, 1};
  std::optional<double> duration_s;
  std::size_t stride_steps = 10;
  double cruise_keep = 0.25;
  bool no_mining = false;
  sim::NoiseParams noise;
  double radius_m = 50.0;
  LabelerParamOptions labeler;
  unsigned jobs = 2;
  unsigned threads = 0;
  std::string work;
  bool keep_work = false;
  std::uint32_t max_runs = 5000;
  bool quiet = false;
};

// One progress line on stderr at most once per second: done/total, rate, ETA (rewritten in place on a terminal).
class ProgressLine {
 public:
  ProgressLine(bool quiet, std::string unit) : quiet_(quiet), unit_(std::move(unit)), tty_(::isatty(2) == 1) {}
  ~ProgressLine() { finish(); }

  void operator()(const pipeline::BuildProgress& p) {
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

pipeline::SampleParams sample_params(const BuildArgs& args) {
  pipeline::SampleParams p;
  p.window.stride_steps = args.stride_steps;
  p.neighbour_radius_m = args.radius_m;
  p.labeler = args.labeler.params();
  p.validate();
  return p;
}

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

void build_sumo(const BuildArgs& args) {
  pipeline::SumoBuildOptions options;
  for (const std::string& s : args.scenarios) options.scenarios.push_back(s);
  options.train_samples = args.samples;
  options.first_seed = args.seed;
  if (args.split.size() != 3) throw ConfigError("--split takes three run counts: train,val,test (e.g. 8,1,1)");
  options.split = {args.split[0], args.split[1], args.split[2]};
  options.duration_s = args.duration_s;
  options.noise = args.noise;
  options.sample = sample_params(args);
  options.mining.enabled = !args.no_mining;
  options.mining.cruise_keep_fraction = args.cruise_keep;
  options.mining.seed = args.seed;
  options.out = args.out;
  options.work_dir = args.work;
  options.jobs = args.jobs;
  options.threads = args.threads;
  options.keep_work = args.keep_work;
  options.max_runs = args.max_runs;
  options.quiet = true;  // the progress line says what the simulations do
  ProgressLine line(args.quiet, "train samples");
  const pipeline::SumoBuildSession session =
      pipeline::run_sumo_build(options, [&](const pipeline::BuildProgress& p) { line(p); });
  line.finish();
  const pipeline::SumoBuildReport& report = session.build;
  if (report.already_built) {
    std::fprintf(stderr, "dataset build: %s already holds this build (%u runs); nothing to do\n", args.out.c_str(),
                 report.units);
  } else {
    std::fprintf(stderr,
                 "dataset build: %u runs in the dataset (%u simulated and labeled now), %llu samples written in %.1f s "
                 "(%.1f s waiting for simulations, %.1f s labeling)\n",
                 report.units, report.runs_labeled, static_cast<unsigned long long>(report.samples_written),
                 report.seconds, report.simulate_seconds, report.label_seconds);
  }
  fmt::print("{}", data::format_stats_markdown(session.stats));
  fmt::print("\n{}", pipeline::format_mining_markdown(report.mining));
}

// Before any work: the dataset must not be written into (or over) what it is built from.
void check_build_paths(const BuildArgs& args) {
  IoPaths paths;
  paths.input_folder("--argoverse", args.argoverse)
      .input_folder("--maps", args.maps)
      .input_file("--config", args.labeler.config_path);
  for (const std::string& scenario : args.scenarios) paths.input_file("--scenario", scenario);
  paths.output_folder("--out", args.out, FolderWrite::files_into)
      .output_folder("--work", args.work, FolderWrite::files_into);
  paths.check();
}

// True when `out` holds a shard: a build that failed before writing one leaves nothing worth resuming.
bool holds_a_shard(const fs::path& out) {
  std::error_code ec;
  for (fs::recursive_directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".bin" && it->path().filename().string().starts_with("shard-")) return true;
  return false;
}

void run_build_from(const BuildArgs& args) {
  if (!args.argoverse.empty()) {
    if (args.maps.empty()) throw ConfigError("--argoverse needs --maps MAPDIR (the vector-map XML files)");
    build_argoverse(args);
  } else {
    if (args.scenarios.empty()) throw ConfigError("--sumo needs --scenario FILE...");
    if (args.samples == 0) throw ConfigError("--sumo needs --samples N (training samples to reach)");
    build_sumo(args);
  }
}

void run_build(const BuildArgs& args) {
  if (args.argoverse.empty() == !args.sumo)
    throw ConfigError("give exactly one source: --argoverse ROOT or --sumo --scenario FILE...");
  check_build_paths(args);
  std::error_code ec;
  const bool out_existed = fs::exists(args.out, ec);
  try {
    run_build_from(args);
  } catch (...) {
    // A failed first Argoverse attempt that wrote no shard leaves no folder, so the corrected rerun starts clean
    // (a SUMO build keeps its folder: the simulations staged in it are worth resuming).
    if (!args.argoverse.empty() && !out_existed && !holds_a_shard(args.out)) fs::remove_all(args.out, ec);
    throw;
  }
}

struct ExportArgs {
  pipeline::ArgoverseExportOptions options;
  std::size_t stride_steps = 50;
  std::vector<std::uint64_t> seeds{1};
};

void run_export(ExportArgs& args) {
  args.options.window.stride_steps = args.stride_steps;
  args.options.train_seeds = args.seeds;
  const fs::path root = args.options.out;
  IoPaths().input_file("--scenario", args.options.scenario).output_folder("--out", root, FolderWrite::replaced).check();
  // Exported beside ROOT and swapped in whole: an export into an old one keeps none of its stale files (which
  // the next dataset build would read), and a failed export leaves the old one as it was.
  StagedOutputs outputs;
  args.options.out = outputs.replacement_folder(root);
  const pipeline::ArgoverseExportReport report = pipeline::export_argoverse(args.options);
  outputs.commit();
  args.options.out = root;
  for (const auto& [split, files] : report.files)
    std::fprintf(stderr, "export-argoverse: %s: %llu files (%llu with an AGENT SUMO cannot label)\n", split.c_str(),
                 static_cast<unsigned long long>(files),
                 static_cast<unsigned long long>(
                     report.agent_truth_unlabelable.count(split) ? report.agent_truth_unlabelable.at(split) : 0));
  std::fprintf(stderr, "export-argoverse: %zu maps in %s/map_files, %llu windows skipped for gaps; wrote %s\n",
               report.map_files.size(), args.options.out.c_str(),
               static_cast<unsigned long long>(report.windows_skipped), args.options.out.c_str());
}

void add_noise_options(CLI::App* cmd, sim::NoiseParams& noise) {
  cmd->add_option("--noise", noise.position_sigma_m, "Recording noise: white position sigma per axis, metres")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--bias", noise.bias_sigma_m, "Recording noise: drifting bias sigma per axis, metres")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--drop", noise.drop_probability, "Recording noise: probability that a sample is lost")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.99));
  cmd->add_flag("!--no-driver-behaviour", noise.driver.enabled,
                "Record SUMO's path as it is: no in-lane wander, corner cutting or cut tracks (scenarios/README.md)");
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
      "    labeler's; stops at the first cycle end with N train samples.\n"
      "Windows that are not labelable are counted by reason (`actseq dataset stats`). Deterministic: the same\n"
      "options give the same bytes for any --threads / --jobs; a killed build resumes where it stopped.\n"
      "Writes OUT/stats/ (Table I), OUT/build_report.json (time, peak memory, load) and, for SUMO, OUT/mining.md.");
  build->add_option("--argoverse", args->argoverse, "Argoverse 1 forecasting root folder")
      ->check(CLI::ExistingDirectory);
  build->add_flag("--sumo", args->sumo, "Build from SUMO simulations");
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
  build->add_option("--scenario", args->scenarios, "SUMO: scenario files (JSON)")->check(CLI::ExistingFile);
  build->add_option("--samples", args->samples, "SUMO: training samples to reach (1 .. 1000000000)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000000}));
  build
      ->add_option("--seed", args->seed,
                   "SUMO: seed of run 0 (run r uses seed + r; also seeds the mining rule; 0 .. 4294967295)")
      ->capture_default_str()
      ->check(seed_range());
  build->add_option("--split", args->split, "SUMO: train,val,test runs per repeating cycle (each 0 .. 1000)")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str()
      ->check(CLI::Range(std::uint32_t{0}, std::uint32_t{1000}));
  build->add_option("--duration", args->duration_s, "SUMO: simulated seconds per run (default: the scenario's)")
      ->check(CLI::Range(1.0, 86400.0));
  build->add_option("--stride", args->stride_steps, "SUMO: steps between window starts of one vehicle (10 = 1 s)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000}));
  build
      ->add_option(
          "--cruise-keep", args->cruise_keep,
          "SUMO mining: fraction of pure-cruise windows kept (windows with a turn or lane change are all kept)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  build->add_flag("--no-mining", args->no_mining, "SUMO: keep every labelable window");
  add_noise_options(build, args->noise);
  build->add_option("--radius", args->radius_m, "Other agents kept within this distance of the target at t0 (0 = all)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10000.0));
  add_labeler_param_options(*build, args->labeler);
  build->add_option("--jobs", args->jobs, "SUMO: simulations at once (processes, 1 .. 64)")
      ->capture_default_str()
      ->check(jobs_range());
  build->add_option("--threads", args->threads, "Labeling threads (0 = all cores, at most 1024)")
      ->capture_default_str()
      ->check(threads_range());
  build->add_option("--work", args->work, "SUMO: work folder for runs and staged shards (default OUT/.work)");
  build->add_flag("--keep-work", args->keep_work, "SUMO: keep the work folder after the build");
  build->add_option("--max-runs", args->max_runs, "SUMO: give up after this many runs per scenario (1 .. 1000000)")
      ->capture_default_str()
      ->check(CLI::Range(std::uint32_t{1}, std::uint32_t{1000000}));
  build->add_flag("--quiet", args->quiet, "No progress line");
  build->footer(
      "Examples:\n"
      "  actseq dataset build --argoverse ~/argoverse --maps ~/argoverse/map_files --out datasets/av1\n"
      "  actseq dataset build --sumo --scenario scenarios/grid_town.json scenarios/arterial.json --samples 200000 "
      "--out datasets/sumo");
  build->callback([args] { run_build(*args); });

  CLI::App* sim = app.get_subcommand("sim");
  auto exp = std::make_shared<ExportArgs>();
  CLI::App* export_cmd = sim->add_subcommand(
      "export-argoverse",
      "Write a SUMO world in Argoverse 1 forecasting layout: ROOT/{train,val}/data/<n>.csv (5 s windows of noisy\n"
      "recordings, one AGENT each, an AV and OTHERS within --radius), ROOT/test_obs/data (2 s files),\n"
      "ROOT/<split>/agent_truth.csv (SUMO's actions of each AGENT), ROOT/map_files/ (each run's network as\n"
      "Argoverse 1 XML; one city per run) and ROOT/export.json. Seeds of different splits are different runs.");
  export_cmd->add_option("--scenario", exp->options.scenario, "Scenario file (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  export_cmd->add_option("--out", exp->options.out, "Root folder of the Argoverse layout (replaced as a whole)")
      ->required();
  export_cmd->add_option("--seeds", exp->seeds, "Seeds of the train runs (each 0 .. 4294967295, once in all splits)")
      ->delimiter(',')
      ->capture_default_str()
      ->check(seed_range());
  export_cmd->add_option("--val-seeds", exp->options.val_seeds, "Seeds of the val runs")
      ->delimiter(',')
      ->check(seed_range());
  export_cmd->add_option("--test-seeds", exp->options.test_seeds, "Seeds of the test_obs runs")
      ->delimiter(',')
      ->check(seed_range());
  export_cmd->add_option("--duration", exp->options.duration_s, "Simulated seconds per run (default: the scenario's)")
      ->check(CLI::Range(1.0, 86400.0));
  export_cmd->add_option("--stride", exp->stride_steps, "Steps between window starts of one vehicle (50 = disjoint)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000}));
  export_cmd->add_option("--radius", exp->options.radius_m, "Other vehicles within this distance of the AGENT")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 10000.0));
  export_cmd
      ->add_option("--max-files-per-run", exp->options.max_files_per_run,
                   "At most this many files per run (0 = all; at most 100000000)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{0}, std::size_t{100000000}));
  add_noise_options(export_cmd, exp->options.noise);
  export_cmd->add_option("--jobs", exp->options.jobs, "Simulations at once (processes, 1 .. 64)")
      ->capture_default_str()
      ->check(jobs_range());
  export_cmd->add_flag("--keep-runs", exp->options.keep_runs, "Keep the simulation run folders (ROOT/.runs)");
  export_cmd->add_flag("--quiet", exp->options.quiet, "No simulation messages");
  export_cmd->footer(
      "Example:\n  actseq sim export-argoverse --scenario scenarios/grid_town.json --seeds 1,2,3 --val-seeds 4 "
      "--test-seeds 5 --out out/gt-av1\n"
      "  actseq dataset build --argoverse out/gt-av1 --maps out/gt-av1/map_files --out datasets/gt-av1");
  export_cmd->callback([exp] { run_export(*exp); });
}

}  // namespace actseq::cli
