// actseq sim check-labeler: simulate a scenario over seeds, label what was recorded, compare with SUMO truth.
#include <filesystem>
#include <iostream>
#include <memory>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/studies/labeler_check.hpp"
#include "commands.hpp"
#include "labeler_options.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

namespace {

struct CheckArgs {
  std::string scenario;
  std::vector<std::uint64_t> seeds;
  std::vector<double> noise{0.0, 0.3, 0.6, 1.0};
  std::optional<double> duration_s;
  std::size_t stride_steps = 10;
  LabelerParamOptions labeler;
  unsigned jobs = 2;
  unsigned threads = 0;
  std::size_t failure_pictures = 8;
  bool no_driver_behaviour = false;
  std::string out;
};

void run_check(const CheckArgs& args) {
  reject_duplicate_seeds(args.seeds, "--seeds");
  IoPaths()
      .input_file("--scenario", args.scenario)
      .input_file("--config", args.labeler.config_path)
      .output_folder("--out", args.out, FolderWrite::files_into)
      .check();
  studies::LabelerCheckStudy study;
  study.simulation.scenario = args.scenario;
  study.simulation.seeds = args.seeds.empty() ? std::vector<std::uint64_t>{1} : args.seeds;
  study.simulation.duration_s = args.duration_s;
  study.simulation.jobs = args.jobs;
  study.check.noise_levels_m = args.noise;
  study.check.window.stride_steps = args.stride_steps;
  study.check.threads = args.threads;
  study.check.failure_examples = args.failure_pictures;
  study.check.labeler = args.labeler.params();
  // The recording drives like people unless switched off (scenarios/README.md, "Driver behaviour").
  study.check.reference_noise.driver = sim::read_scenario(args.scenario).driver_behaviour;
  if (args.no_driver_behaviour) study.check.reference_noise.driver.enabled = false;
  study.out = args.out;
  study.validate();
  const studies::LabelerCheckReport report = studies::run_labeler_check_study(
      study, [](const std::string& message) { std::cerr << "check-labeler: " << message << "\n"; });
  std::cout << studies::to_markdown(report, study.check);
  std::cerr << "check-labeler: wrote " << study.out.string() << "/report.json, report.md, confusion_*.png, failures/\n";
}

}  // namespace

void register_check_labeler_command(CLI::App& command) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = &command;
  cmd->add_option("--scenario", args->scenario, "Scenario file (JSON, see scenarios/README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--seeds", args->seeds, "Simulation seeds, comma separated, each once (default: 1; 0 .. 4294967295)")
      ->delimiter(',')
      ->check(seed_range());
  cmd->add_option("--noise", args->noise, "Noise levels: white position sigma in metres, comma separated (0 .. 100)")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--duration", args->duration_s, "Simulated seconds per seed (default: the scenario's; 0.1 .. 86400)")
      ->check(CLI::Range(0.1, kMaxDurationS));
  cmd->add_option("--stride", args->stride_steps, "Steps between window starts of one vehicle (1 .. 1000)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, kMaxStrideSteps));
  add_labeler_param_options(*cmd, args->labeler);
  cmd->add_option("--jobs", args->jobs, "Simulations at once (processes, 1 .. 64)")
      ->capture_default_str()
      ->check(jobs_range());
  cmd->add_option("--threads", args->threads, "Labeling threads (0 = all cores, at most 1024)")
      ->capture_default_str()
      ->check(threads_range());
  cmd->add_option("--failure-pictures", args->failure_pictures,
                  "Pictures of failing windows per noise level (0 .. 1000)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{0}, std::size_t{1000}));
  cmd->add_flag("--no-driver-behaviour", args->no_driver_behaviour,
                "Label SUMO's path as it is: no in-lane wander, corner cutting or cut tracks (the step-3 recording)");
  cmd->add_option("--out", args->out, "Output folder: report.json, report.md, confusion_*.png/csv, failures/, runs/")
      ->required();
  cmd->callback([args] { run_check(*args); });
}

}  // namespace actseq::cli
