// actseq sim ... commands: run a SUMO scenario and write a recording with its ground truth.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/sim/run.hpp"
#include "actseq/sim/scenario.hpp"
#include "commands.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

namespace {

struct SimRunArgs {
  std::string scenario;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  sim::NoiseParams noise;
  std::vector<std::string> driver_overrides;  // key=value, applied over the scenario's driver_behaviour
  bool no_driver_behaviour = false;
  std::string out;
  bool quiet = false;
  bool sumo_warnings = false;
};

// Progress on stderr at most once per wall-clock second: simulated time, vehicles, simulation speed.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet) : quiet_(quiet), start_(Clock::now()), last_(start_) {}

  void operator()(const sim::RunProgress& p) {
    if (quiet_) return;
    const auto now = Clock::now();
    const bool last_step = p.sim_time_s >= p.end_s - 1e-9;
    if (!last_step && now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    const double wall_s = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "sim: t=%.0f/%.0f s, %zu vehicles on the road (%zu seen), %.0f steps/s\n", p.sim_time_s,
                 p.end_s, p.vehicles_now, p.vehicles_seen, wall_s > 0 ? static_cast<double>(p.steps) / wall_s : 0.0);
  }
  double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_;
  Clock::time_point start_;
  Clock::time_point last_;
};

void run_command(const SimRunArgs& args) {
  sim::ScenarioRunRequest request;
  request.scenario = args.scenario;
  request.options.seed = args.seed;
  request.options.duration_s = args.duration_s;
  request.options.noise = args.noise;
  request.options.show_sumo_warnings = args.sumo_warnings;
  request.driver_overrides = args.driver_overrides;
  request.no_driver_behaviour = args.no_driver_behaviour;
  request.out = args.out;

  ProgressPrinter printer(args.quiet);
  const sim::SimulationRun run = sim::run_scenario_file(request, [&](const sim::RunProgress& p) { printer(p); });

  if (!args.quiet) {
    const auto reasons = run.truth.not_labelable_counts();
    std::size_t not_labelable = 0;
    for (const std::size_t n : reasons) not_labelable += n;
    std::fprintf(stderr,
                 "sim: %s seed %llu: %zu vehicles (%zu not labelable), %zu steps, lane change duration %.2f s, "
                 "%.1f s wall; wrote %s\n",
                 run.scenario_name.c_str(), static_cast<unsigned long long>(run.draws.seed), run.truth.vehicles.size(),
                 not_labelable, run.truth.steps, run.draws.lane_change_duration_s, printer.elapsed_s(),
                 args.out.c_str());
  }
}

}  // namespace

void register_sim_commands(CLI::App& sim_group) {
  CLI::App* sim = &sim_group;
  sim->require_subcommand(1);

  auto args = std::make_shared<SimRunArgs>();
  CLI::App* run = sim->add_subcommand("run", "Run a scenario in SUMO (libsumo): noisy recording + ground truth");
  run->footer(
      "Writes, into --out:\n"
      "  tracks.csv    noisy vehicle-centre tracks, Argoverse 1 forecasting CSV layout (what a labeler sees)\n"
      "  truth.csv     TRACK_ID,TIMESTAMP,X,Y,LANE_ID,ACTION noise-free, ACTION in c/tl/tr/ll/lr\n"
      "                (empty for vehicles that are not labelable: u-turn, teleport)\n"
      "  vehicles.csv  per vehicle: type, labelable flag and reason, ordered action sequence\n"
      "  map.net.xml   the (rotated) SUMO network, readable by `actseq map info`\n"
      "  manifest.json scenario, seeds, SUMO version, network hash, lane change duration, counts\n"
      "  sumo/         generated network and demand files, tool logs\n"
      "Example: actseq sim run --scenario scenarios/intersection4.json --seed 7 --out runs/x4");
  run->add_option("--scenario", args->scenario, "Scenario file (JSON, see scenarios/README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("--seed", args->seed,
                  "Run seed (default: the scenario's); drives SUMO, demand, lane change "
                  "duration, rotation range and noise; 0 .. 4294967295")
      ->check(seed_range());
  run->add_option("--duration", args->duration_s, "Simulated seconds (default: the scenario's)")
      ->check(CLI::Range(0.1, 86400.0));
  run->add_option("--noise", args->noise.position_sigma_m, "White position noise sigma per axis, metres")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  run->add_option("--bias", args->noise.bias_sigma_m, "Drifting bias sigma per axis (Ornstein-Uhlenbeck), metres")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  run->add_option("--bias-time", args->noise.bias_time_constant_s, "Bias correlation time, seconds")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1e6));
  run->add_option("--drop", args->noise.drop_probability, "Probability that a recorded sample is lost")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.99));
  run->add_flag("--no-driver-behaviour", args->no_driver_behaviour,
                "Record SUMO's path as it is: no in-lane wander, corner cutting or cut tracks");
  run->add_option("--driver", args->driver_overrides,
                  "Change one driver-behaviour parameter over the scenario's, e.g. --driver wander_amplitude_max_m=0.4 "
                  "(scenarios/README.md lists them)");
  run->add_option("--out", args->out, "Output folder (created; files in it are replaced atomically)")->required();
  run->add_flag("--quiet", args->quiet, "No progress output");
  run->add_flag("--sumo-warnings", args->sumo_warnings, "Let SUMO print its warnings (teleports, ...) on stderr");
  run->callback([args] { run_command(*args); });
}

}  // namespace actseq::cli
