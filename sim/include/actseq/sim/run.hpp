// One scenario run end to end: build inputs, simulate, record truth, add noise; in memory and as an output folder.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "actseq/data/signals.hpp"
#include "actseq/data/track.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/sim/ground_truth.hpp"
#include "actseq/sim/noise.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/sim/scenario_build.hpp"
#include "actseq/sim/simulator.hpp"

namespace actseq::sim {

struct RunOptions {
  std::optional<std::uint64_t> seed;  // default: the scenario's
  std::optional<double> duration_s;   // default: the scenario's
  NoiseParams noise;
  std::filesystem::path work_dir;  // generated SUMO inputs and logs (required)
  bool show_sumo_warnings = false;

  void validate() const;  // throws ConfigError
};

struct RunProgress {
  double sim_time_s = 0;
  double end_s = 0;
  std::size_t steps = 0;
  std::size_t vehicles_now = 0;
  std::size_t vehicles_seen = 0;
};
// Called once per simulated second (and after the last step).
using ProgressCallback = std::function<void(const RunProgress&)>;

// Everything a run produced. The pipeline compares `recording` (what a labeler sees) with `truth`.
struct SimulationRun {
  std::string scenario_name;
  std::filesystem::path scenario_file;
  RunDraws draws;
  double duration_s = 0;
  std::string engine_version;  // "SUMO 1.15.0"
  std::filesystem::path net_file;
  map::LaneGraph graph;   // the network as actseq reads it
  GroundTruth truth;      // noise-free
  data::Scene recording;  // recorded tracks of vehicle centres, Argoverse 1 layout (city = scenario name)
  NoiseParams noise;
  NoiseReport noise_report;
  std::size_t teleports = 0;
  std::size_t arrivals = 0;
  std::string layout_json;     // network.generated: what the layout drew (manifest "layout"); empty otherwise
  data::SignalRecord signals;  // traffic-light states per step, changes only (none: the network has no lights)
};

// Steps an already started simulator for `duration_s` (rounded to whole steps), recording every step; `signals`
// (when given) receives the traffic-light states of every step.
GroundTruth record_simulation(Simulator& simulator, const map::LaneGraph& graph, double duration_s, double step_s,
                              const ProgressCallback& progress = {}, std::size_t* teleports = nullptr,
                              std::size_t* arrivals = nullptr, data::SignalRecord* signals = nullptr);

// prepare_scenario + start + record_simulation + close + make_recording (driver behaviour, then noise).
// `simulator` is usually a LibsumoSimulator.
SimulationRun run_scenario(const Scenario& scenario, const RunOptions& options, Simulator& simulator,
                           const ProgressCallback& progress = {});

// How run_into writes its folder: staged beside it and swapped in whole (`sim run`: a failed run leaves an older
// folder as it was, and a new run keeps none of an older run's files), or in place (the run batches: their parent
// folder is locked, and a run counts as done only once its manifest.json, which write_run writes last, exists).
enum class RunFolderWrite { staged, in_place };

// `actseq sim run` and each run of a batch: run_scenario in SUMO (a LibsumoSimulator) and write_run into `out`. SUMO's
// generated inputs and logs go to out/sumo (options.work_dir is set here).
SimulationRun run_into(const Scenario& scenario, RunOptions options, const std::filesystem::path& out,
                       const ProgressCallback& progress = {}, RunFolderWrite write = RunFolderWrite::staged);

// Output folder (each file atomic): tracks.csv (noisy, Argoverse 1 CSV), truth.csv, vehicles.csv, map.net.xml,
// signals.csv (traffic-light states, data/signals.hpp), manifest.json. Formats: scenarios/README.md.
void write_run(const SimulationRun& run, const std::filesystem::path& out_dir);
// truth.csv: TRACK_ID,TIMESTAMP,X,Y,LANE_ID,ACTION (ACTION empty for every row of a vehicle that is not labelable).
std::string format_truth_csv(const GroundTruth& truth);
// vehicles.csv: TRACK_ID,TYPE,VCLASS,LENGTH,SAMPLES,LABELABLE,REASON,SEQUENCE
std::string format_vehicles_csv(const GroundTruth& truth);
std::string format_manifest(const SimulationRun& run);  // JSON text
// FNV-1a 64 (hex) of a SUMO net file from its <net> element on: the header comment holds a date and local paths.
std::string network_hash(const std::filesystem::path& net_file);

// `actseq sim run` from its options: the scenario file, the run's options, changes to the scenario's driver
// behaviour ("key=value", or off), the run folder.
struct ScenarioRunRequest {
  std::filesystem::path scenario;
  RunOptions options;  // options.noise.driver is the scenario's, changed by driver_overrides
  std::vector<std::string> driver_overrides;
  bool no_driver_behaviour = false;
  std::filesystem::path out;  // replaced as a whole (staged)
};

// Checks the paths (the scenario may not lie inside the run folder) before reading the scenario, then run_into.
SimulationRun run_scenario_file(const ScenarioRunRequest& request, const ProgressCallback& progress = {});

}  // namespace actseq::sim
