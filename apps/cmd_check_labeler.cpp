// actseq sim check-labeler: simulate a scenario over seeds, label what was recorded, compare with SUMO truth.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/eval/report.hpp"
#include "actseq/pipeline/labeler_check.hpp"
#include "actseq/sim/run_batch.hpp"
#include "actseq/sim/run_folder.hpp"
#include "actseq/sim/scenario.hpp"
#include "commands.hpp"
#include "plot_labels.hpp"

namespace actseq::cli {

namespace {

namespace fs = std::filesystem;

struct CheckArgs {
  std::string scenario;
  std::vector<std::uint64_t> seeds;
  std::vector<double> noise{0.0, 0.3, 0.6, 1.0};
  std::optional<double> duration_s;
  std::size_t stride_steps = 10;
  std::string config_path;
  std::vector<std::string> overrides;
  unsigned jobs = 2;
  unsigned threads = 0;
  std::size_t failure_pictures = 8;
  bool no_driver_behaviour = false;
  std::string out;
};

std::string sequence_slug(const std::vector<data::Action>& sequence) {
  std::string out;
  for (auto a : sequence) out += (out.empty() ? "" : "-") + std::string(data::to_code(a));
  return out.empty() ? "none" : out;
}

void run_check(const CheckArgs& args) {
  pipeline::LabelerCheckOptions options;
  options.noise_levels_m = args.noise;
  options.window.stride_steps = args.stride_steps;
  options.threads = args.threads;
  options.failure_examples = args.failure_pictures;
  options.labeler =
      args.config_path.empty() ? labeler::LabelerParams{} : labeler::load_labeler_params(args.config_path);
  for (const auto& o : args.overrides) labeler::apply_param_override(options.labeler, o);
  // The recording drives like people unless switched off (scenarios/README.md, "Driver behaviour").
  options.reference_noise.driver = sim::read_scenario(args.scenario).driver_behaviour;
  if (args.no_driver_behaviour) options.reference_noise.driver.enabled = false;
  options.validate();

  const fs::path out(args.out);
  sim::RunBatchOptions batch;
  batch.scenario = args.scenario;
  batch.seeds = args.seeds.empty() ? std::vector<std::uint64_t>{1} : args.seeds;
  batch.duration_s = args.duration_s;
  batch.jobs = args.jobs;
  std::cerr << fmt::format("check-labeler: simulating {} seed(s) of {} ({} at a time)\n", batch.seeds.size(),
                           args.scenario, batch.jobs);
  const auto dirs = sim::run_batch(batch, out / "runs");
  std::vector<sim::TruthRun> runs;
  for (const auto& d : dirs) runs.push_back(sim::read_truth_run(d));
  std::cerr << "check-labeler: labeling tracks and 5 s windows\n";
  const auto report =
      pipeline::check_labeler(runs, options, [](const std::string& m) { std::cerr << "check-labeler: " << m << "\n"; });

  write_file_atomically(out / "report.json", pipeline::to_json(report, options).dump(2) + "\n");
  std::string md = pipeline::to_markdown(report, options);
  md += "\nConfusion matrices (5 s windows, rows = truth): ";
  for (const auto& level : report.levels) {
    const std::string tag = fmt::format("noise_{:.1f}", level.sigma_m);
    eval::write_confusion_csv(level.window_steps.confusion, out / fmt::format("confusion_{}.csv", tag));
    eval::write_confusion_png(level.window_steps.confusion, out / fmt::format("confusion_{}.png", tag),
                              fmt::format("{}: labeler vs truth, noise {:.1f} m", report.scenario, level.sigma_m));
    md += fmt::format("[{0}](confusion_{0}.png) ", tag);
    std::size_t n = 0;
    for (const auto& f : level.failures) {
      const fs::path png = out / "failures" / tag /
                           fmt::format("{:02}_{}_{}_{}_truth_{}_label_{}.png", n++, f.kind, f.run, f.window.id,
                                       sequence_slug(data::ordered_sequence(f.truth)), sequence_slug(f.labels.ordered));
      const auto run = std::find_if(runs.begin(), runs.end(), [&](const auto& r) { return r.dir.filename() == f.run; });
      plot_track_labels(run->graph, f.window, f.labels, png);
    }
  }
  md += "\n\nPictures of failing windows: `failures/noise_*/` (file names give truth and labeler sequences).\n";
  write_file_atomically(out / "report.md", md);
  std::cout << pipeline::to_markdown(report, options);
  std::cerr << fmt::format("check-labeler: wrote {}/report.json, report.md, confusion_*.png, failures/\n",
                           out.string());
}

}  // namespace

void register_check_labeler_command(CLI::App& app) {
  CLI::App* sim = app.get_subcommand("sim");
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = sim->add_subcommand(
      "check-labeler",
      "Measure the labeler against SUMO ground truth.\n"
      "Simulates the scenario once per seed (parallel processes, noise-free), adds driver behaviour SUMO lacks\n"
      "(in-lane wander, corner cutting, tracks cut anywhere; --no-driver-behaviour), then for each noise level adds\n"
      "detector-like noise (white sigma, drifting bias scaled with it, 2% dropped samples; level 0 = clean),\n"
      "labels whole tracks and every 5 s window on its own (as Argoverse forces) and compares step by step.\n"
      "A truth-labelable window the labeler rejects counts as an error. Simulations are reused on a rerun.\n"
      "Example: actseq sim check-labeler --scenario scenarios/arterial.json --seeds 1,2,3 --out out/check");
  cmd->add_option("--scenario", args->scenario, "Scenario file (JSON, see scenarios/README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--seeds", args->seeds, "Simulation seeds, comma separated (default: 1)")->delimiter(',');
  cmd->add_option("--noise", args->noise, "Noise levels: white position sigma in metres, comma separated")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--duration", args->duration_s, "Simulated seconds per seed (default: the scenario's)");
  cmd->add_option("--stride", args->stride_steps, "Steps between window starts of one vehicle")->capture_default_str();
  cmd->add_option("--config", args->config_path, "Labeler parameters (JSON; see actseq label --print-config)");
  cmd->add_option("--set", args->overrides, "Override one labeler parameter, e.g. --set lanes.use_heading=false");
  cmd->add_option("--jobs", args->jobs, "Simulations at once (processes)")->capture_default_str();
  cmd->add_option("--threads", args->threads, "Labeling threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--failure-pictures", args->failure_pictures, "Pictures of failing windows per noise level")
      ->capture_default_str();
  cmd->add_flag("--no-driver-behaviour", args->no_driver_behaviour,
                "Label SUMO's path as it is: no in-lane wander, corner cutting or cut tracks (the step-3 recording)");
  cmd->add_option("--out", args->out, "Output folder: report.json, report.md, confusion_*.png/csv, failures/, runs/")
      ->required();
  cmd->callback([args] { run_check(*args); });
}

}  // namespace actseq::cli
