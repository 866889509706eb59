// actseq sim export-argoverse: a SUMO world written in Argoverse 1 forecasting layout (studies/argoverse_export.hpp).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "actseq/studies/argoverse_export.hpp"
#include "commands.hpp"
#include "noise_options.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

namespace {

struct ExportArgs {
  studies::ArgoverseExportOptions options;
  std::size_t stride_steps = 50;
  std::vector<std::uint64_t> seeds{1};
};

void run_export(ExportArgs& args) {
  args.options.window.stride_steps = args.stride_steps;
  args.options.train_seeds = args.seeds;
  const studies::ArgoverseExportReport report = studies::export_argoverse(args.options);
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

void register_export_argoverse_command(CLI::App& command) {
  auto exp = std::make_shared<ExportArgs>();
  CLI::App* export_cmd = &command;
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
  add_noise_options(*export_cmd, exp->options.noise);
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
