// actseq dataset build in actseq-sim: the --sumo build (simulated runs, labeled, mined), beside the build from
// Argoverse files that the light actseq runs too.
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/data/dataset_stats.hpp"
#include "actseq/studies/build_report_sumo.hpp"
#include "commands.hpp"
#include "dataset_build_args.hpp"
#include "noise_options.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

namespace {

struct SumoBuildArgs {
  BuildArgs common;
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
  std::optional<std::uint32_t> unit;             // --unit: stage this unit alone (a Slurm array task)
  bool merge = false;                            // --merge: finalize from staged units, simulate nothing
  std::optional<std::uint32_t> units_of_rounds;  // --units-of-rounds: print the array spec, build nothing
};

// --scenario, --samples, --seed, --split, --duration, --stride, --cruise-keep, --no-mining and the noise options.
void add_sampling_options(CLI::App& build, SumoBuildArgs& sumo) {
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
  build.add_option("--stride", sumo.common.stride_steps, "SUMO: steps between window starts of one vehicle (10 = 1 s)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000}));
  build
      .add_option("--cruise-keep", sumo.cruise_keep,
                  "SUMO mining: fraction of pure-cruise windows kept (windows with a turn or lane change are all kept)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  build.add_flag("--no-mining", sumo.no_mining, "SUMO: keep every labelable window");
  add_noise_options(build, sumo.noise);
}

void add_work_options(CLI::App& build, SumoBuildArgs& sumo) {
  build.add_option("--work", sumo.work, "SUMO: work folder for runs and staged shards (default OUT/.work)");
  build.add_flag("--keep-work", sumo.keep_work, "SUMO: keep the work folder after the build");
  build.add_option("--max-runs", sumo.max_runs, "SUMO: give up after this many runs per scenario (1 .. 1000000)")
      ->capture_default_str()
      ->check(CLI::Range(std::uint32_t{1}, std::uint32_t{1000000}));
}

// The build split over a cluster (scripts/slurm/): the same command line plus one of these.
void add_array_options(CLI::App& build, SumoBuildArgs& sumo) {
  auto* unit = build
                   .add_option("--unit", sumo.unit,
                               "SUMO: simulate and stage unit N alone into WORK/units/ (a Slurm array task; "
                               "0 .. 999998)")
                   ->check(CLI::Range(std::uint32_t{0}, std::uint32_t{999998}));
  auto* merge = build.add_flag("--merge", sumo.merge,
                               "SUMO: finalize OUT from the units staged alone, simulating none (names the missing)");
  auto* rounds = build
                     .add_option("--units-of-rounds", sumo.units_of_rounds,
                                 "SUMO: print the units of the first K rounds as an sbatch --array spec and exit")
                     ->check(CLI::Range(std::uint32_t{1}, std::uint32_t{999999}));
  unit->excludes(merge)->excludes(rounds);
  merge->excludes(rounds);
}

void build_sumo(const SumoBuildArgs& sumo) {
  const BuildArgs& args = sumo.common;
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
  options.simulate = !sumo.merge;
  if (sumo.units_of_rounds) {
    fmt::print("{}\n", studies::units_of_rounds(options, *sumo.units_of_rounds));
    return;
  }
  if (sumo.unit) {
    const studies::SumoUnitReport unit = studies::stage_sumo_unit(options, data::BuildUnit{*sumo.unit});
    std::fprintf(stderr, "dataset build: unit %u (%s seed %llu, %s) %s %llu samples in %s\n", unit.unit.value(),
                 unit.scenario.c_str(), static_cast<unsigned long long>(unit.seed), unit.split.c_str(),
                 unit.already_staged ? "was staged already:" : "staged:", static_cast<unsigned long long>(unit.samples),
                 unit.folder.c_str());
    return;
  }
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
                 "dataset build: %u runs in the dataset (%u simulated and labeled now, %u staged alone taken in), %llu "
                 "samples written in %.1f s (%.1f s waiting for simulations, %.1f s labeling)\n",
                 report.units, report.runs_labeled, report.runs_imported,
                 static_cast<unsigned long long>(report.samples_written), report.seconds, report.simulate_seconds,
                 report.label_seconds);
  }
  fmt::print("{}", data::format_stats_markdown(session.stats));
  fmt::print("\n{}", studies::format_mining_markdown(report.mining));
}

void run_build(const SumoBuildArgs& sumo) {
  const BuildArgs& args = sumo.common;
  require_one_source(args);
  IoPaths paths;
  add_input_paths(paths, args);
  for (const std::string& scenario : sumo.scenarios) paths.input_file("--scenario", scenario);
  add_output_path(paths, args);
  paths.output_folder("--work", sumo.work, FolderWrite::files_into);
  paths.check();
  if (args.argoverse.empty())
    build_sumo(sumo);
  else
    build_argoverse(args);
}

}  // namespace

void register_dataset_build_sumo_command(CLI::App& build) {
  auto sumo = std::make_shared<SumoBuildArgs>();
  BuildArgs& args = sumo->common;
  add_argoverse_option(build, args);
  build.add_flag("--sumo", args.sumo, "Build from SUMO simulations");
  add_output_options(build, args);
  add_sampling_options(build, *sumo);
  add_sample_options(build, args);
  build.add_option("--jobs", sumo->jobs, "SUMO: simulations at once (processes, 1 .. 64)")
      ->capture_default_str()
      ->check(jobs_range());
  add_threads_option(build, args);
  add_work_options(build, *sumo);
  add_array_options(build, *sumo);
  add_quiet_option(build, args);
  build.footer(std::string(kArgoverseBuildExample) +
               "\n  actseq dataset build --sumo --scenario scenarios/grid_town.json scenarios/arterial.json "
               "--samples 200000 --out datasets/sumo"
               "\n  (on Slurm: the same command with --unit N per array task, then --merge; scripts/slurm/)");
  build.callback([sumo] { run_build(*sumo); });
}

}  // namespace actseq::cli
