// Scenario run: the simulation loop around the recorder, and the composition of build, simulate, record.
#include "actseq/sim/run.hpp"

#include <fmt/format.h>

#include <cmath>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/core/staged_outputs.hpp"
#include "actseq/sim/driver_behaviour.hpp"
#include "actseq/sim/libsumo_simulator.hpp"
#include "actseq/sim/signal_recorder.hpp"

namespace actseq::sim {

void RunOptions::validate() const {
  if (duration_s && !(*duration_s > 0 && *duration_s <= 86400))
    throw ConfigError(fmt::format("duration must be in (0, 86400] s, got {}", *duration_s));
  if (work_dir.empty()) throw ConfigError("run options: work_dir (where SUMO inputs are generated) is required");
  noise.validate();
}

GroundTruth record_simulation(Simulator& simulator, const map::LaneGraph& graph, double duration_s, double step_s,
                              const ProgressCallback& progress, std::size_t* teleports, std::size_t* arrivals,
                              data::SignalRecord* signals) {
  const auto steps = static_cast<std::size_t>(std::llround(duration_s / step_s));
  GroundTruthRecorder recorder(graph, step_s, steps);
  SignalRecorder signal_recorder(step_s);
  const auto steps_per_report = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(1.0 / step_s)));
  std::size_t arrival_count = 0;
  for (std::size_t k = 1; k <= steps; ++k) {
    simulator.step();
    recorder.observe(simulator);
    if (signals) signal_recorder.observe(simulator, k);
    arrival_count += simulator.arrived_ids().size();
    if (progress && (k % steps_per_report == 0 || k == steps))
      progress(
          RunProgress{simulator.time_s(), duration_s, k, simulator.vehicle_ids().size(), recorder.vehicles_seen()});
  }
  if (teleports) *teleports = recorder.teleports_seen();
  if (arrivals) *arrivals = arrival_count;
  if (signals) *signals = std::move(signal_recorder).finish();
  return std::move(recorder).finish();
}

SimulationRun run_scenario(const Scenario& scenario, const RunOptions& options, Simulator& simulator,
                           const ProgressCallback& progress) {
  options.validate();
  SimulationRun run;
  run.scenario_name = scenario.name;
  run.scenario_file = scenario.file;
  run.duration_s = options.duration_s.value_or(scenario.duration_s);
  run.noise = options.noise;

  PreparedScenario prepared =
      prepare_scenario(scenario, options.seed.value_or(scenario.seed), run.duration_s, options.work_dir);
  prepared.config.show_sumo_warnings = options.show_sumo_warnings;
  run.draws = prepared.draws;
  run.net_file = prepared.net_file;
  run.layout_json = prepared.layout_json;

  simulator.start(prepared.config);
  run.engine_version = simulator.engine_version();
  run.truth = record_simulation(simulator, prepared.graph, run.duration_s, scenario.step_s, progress, &run.teleports,
                                &run.arrivals, &run.signals);
  simulator.close();
  run.graph = std::move(prepared.graph);

  data::Scene clean = run.truth.as_scene(scenario.name);
  clean.source = scenario.name;
  run.recording = make_recording(clean, truth_lanes(run.truth, run.graph), run.graph, options.noise,
                                 run.draws.noise_seed, &run.noise_report);
  return run;
}

SimulationRun run_into(const Scenario& scenario, RunOptions options, const std::filesystem::path& out,
                       const ProgressCallback& progress, RunFolderWrite write) {
  if (write == RunFolderWrite::in_place) {
    options.work_dir = out / "sumo";
    LibsumoSimulator simulator;
    SimulationRun run = run_scenario(scenario, options, simulator, progress);
    write_run(run, out);
    return run;
  }
  StagedOutputs outputs;
  const std::filesystem::path staged = outputs.replacement_folder(out);
  options.work_dir = staged / "sumo";
  LibsumoSimulator simulator;
  SimulationRun run = run_scenario(scenario, options, simulator, progress);
  write_run(run, staged);
  outputs.commit();
  run.net_file = out / run.net_file.lexically_relative(staged);  // where the commit moved it
  return run;
}

SimulationRun run_scenario_file(const ScenarioRunRequest& request, const ProgressCallback& progress) {
  // The run folder is replaced as a whole, so the scenario must not lie inside it.
  IoPaths()
      .input_file("--scenario", request.scenario)
      .output_folder("--out", request.out, FolderWrite::replaced)
      .check();
  const Scenario scenario = read_scenario(request.scenario);
  RunOptions options = request.options;
  options.noise.driver = scenario.driver_behaviour;  // then the command line's changes
  for (const std::string& o : request.driver_overrides) apply_driver_behaviour_override(options.noise.driver, o);
  if (request.no_driver_behaviour) options.noise.driver.enabled = false;
  return run_into(scenario, std::move(options), request.out, progress);
}

}  // namespace actseq::sim
