// The SUMO half of actseq dataset build (--sumo and its options) and actseq sim export-argoverse; built only with
// the SUMO harness (ACTSEQ_HAVE_PIPELINE_SIM).
#include <fmt/format.h>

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
#include "actseq/studies/argoverse_export.hpp"
#include "actseq/studies/build_report_sumo.hpp"
#include "cmd_dataset_build.hpp"
#include "commands.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

namespace fs = std::filesystem;

struct SumoBuildArgs {
  std::vector<std::string> scenarios;
  std::uint64_t samples = 0;
  std::uint64_t seed = 1;
  std::vector<std::uint32_t> split{8, 1, 1};
  std::optional<double> duration_s;
  double cruise_keep = 0.25;
  bool no_mining = false;
  sim::NoiseParams noise;
  unsigned jobs = 2;
  std::string work;
  bool keep_work = false;
  std::uint32_t max_runs = 5000;
};

namespace {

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

std::shared_ptr<SumoBuildArgs> make_sumo_build_args() { return std::make_shared<SumoBuildArgs>(); }

void add_sumo_sampling_options(CLI::App& build, BuildArgs& args) {
  SumoBuildArgs& sumo = *args.sumo_args;
  build.add_option("--scenario", sumo.scenarios, "SUMO: scenario files (JSON)")->check(CLI::ExistingFile);
  build.add_option("--samples", sumo.samples, "SUMO: training samples to reach (1 .. 1000000000)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000000}));
  build
      .add_option("--seed", sumo.seed,
                  "SUMO: seed of run 0 (run r uses seed + r; also seeds the mining rule; 0 .. 4294967295)")
      ->capture_default_str()
      ->check(seed_range());
  build.add_option("--split", sumo.split, "SUMO: train,val,test runs per repeating cycle (each 0 .. 1000)")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str()
      ->check(CLI::Range(std::uint32_t{0}, std::uint32_t{1000}));
  build.add_option("--duration", sumo.duration_s, "SUMO: simulated seconds per run (default: the scenario's)")
      ->check(CLI::Range(1.0, 86400.0));
  build.add_option("--stride", args.stride_steps, "SUMO: steps between window starts of one vehicle (10 = 1 s)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000}));
  build
      .add_option("--cruise-keep", sumo.cruise_keep,
                  "SUMO mining: fraction of pure-cruise windows kept (windows with a turn or lane change are all kept)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  build.add_flag("--no-mining", sumo.no_mining, "SUMO: keep every labelable window");
  add_noise_options(&build, sumo.noise);
}

void add_sumo_jobs_option(CLI::App& build, SumoBuildArgs& sumo) {
  build.add_option("--jobs", sumo.jobs, "SUMO: simulations at once (processes, 1 .. 64)")
      ->capture_default_str()
      ->check(jobs_range());
}

void add_sumo_work_options(CLI::App& build, SumoBuildArgs& sumo) {
  build.add_option("--work", sumo.work, "SUMO: work folder for runs and staged shards (default OUT/.work)");
  build.add_flag("--keep-work", sumo.keep_work, "SUMO: keep the work folder after the build");
  build.add_option("--max-runs", sumo.max_runs, "SUMO: give up after this many runs per scenario (1 .. 1000000)")
      ->capture_default_str()
      ->check(CLI::Range(std::uint32_t{1}, std::uint32_t{1000000}));
}

void add_sumo_input_paths(IoPaths& paths, const SumoBuildArgs& sumo) {
  for (const std::string& scenario : sumo.scenarios) paths.input_file("--scenario", scenario);
}

void add_sumo_output_paths(IoPaths& paths, const SumoBuildArgs& sumo) {
  paths.output_folder("--work", sumo.work, FolderWrite::files_into);
}

void build_sumo(const BuildArgs& args) {
  const SumoBuildArgs& sumo = *args.sumo_args;
  if (sumo.scenarios.empty()) throw ConfigError("--sumo needs --scenario FILE...");
  if (sumo.samples == 0) throw ConfigError("--sumo needs --samples N (training samples to reach)");
  studies::SumoBuildOptions options;
  for (const std::string& s : sumo.scenarios) options.scenarios.push_back(s);
  options.train_samples = sumo.samples;
  options.first_seed = sumo.seed;
  if (sumo.split.size() != 3) throw ConfigError("--split takes three run counts: train,val,test (e.g. 8,1,1)");
  options.split = {sumo.split[0], sumo.split[1], sumo.split[2]};
  options.duration_s = sumo.duration_s;
  options.noise = sumo.noise;
  options.sample = sample_params(args);
  options.mining.enabled = !sumo.no_mining;
  options.mining.cruise_keep_fraction = sumo.cruise_keep;
  options.mining.seed = sumo.seed;
  options.out = args.out;
  options.work_dir = sumo.work;
  options.jobs = sumo.jobs;
  options.threads = args.threads;
  options.keep_work = sumo.keep_work;
  options.max_runs = sumo.max_runs;
  options.quiet = true;  // the progress line says what the simulations do
  ProgressLine line(args.quiet, "train samples");
  const studies::SumoBuildSession session =
      studies::run_sumo_build(options, [&](const pipeline::BuildProgress& p) { line(p); });
  line.finish();
  const studies::SumoBuildReport& report = session.build;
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
  fmt::print("\n{}", studies::format_mining_markdown(report.mining));
}

namespace {

struct ExportArgs {
  studies::ArgoverseExportOptions options;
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
  const studies::ArgoverseExportReport report = studies::export_argoverse(args.options);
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

}  // namespace

void register_export_argoverse_command(CLI::App& app) {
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
