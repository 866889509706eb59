// Dataset build from SUMO: scenarios over a fixed list of seeds until N training samples, split by simulation
// run, labeled by the labeler on noisy recordings, with the SUMO truth labels stored beside them.
//
// Runs (sumo_run_plan.hpp, the pure plan of which runs exist and when the build stops): run r of every scenario
// uses seed `first_seed + r`; its split follows the pattern (default 8 train, 1 val, 1 test, repeating: run 0-7
// train, 8 val, 9 test, 10-17 train, ...), so every scene (run) is in one split only. A round (cycle) is one pattern
// cycle of every scenario; the build stops at the end of the first round whose train samples reach N, so the
// dataset depends on the options only: not on --jobs, --threads or interruptions. This file is the executor: it
// simulates the plan's runs, labels them, stages their shards, resumes from the stage and finalizes the dataset.
//
// Per run: a noise-free simulation in a child process (sim::run_batch; libsumo is a singleton) -> the noise model on
// the truth tracks (seeded by the run's noise seed) -> per vehicle, candidate windows with `window.stride_steps` ->
// windows of a vehicle SUMO cannot label (u-turn, teleport) are excluded ("no SUMO truth"), the rest labeled on their
// own -> the mining rule (dataset_build.hpp) -> samples with truth labels (SUMO's actions on the future grid). The
// run's traffic-light states (signals.csv of the run folder, data/signals.hpp) are stored beside its map as
// OUT/signals/<map key>.csv; they change no sample, shard or index byte.
//
// Folders: OUT is the dataset. Work (default OUT/.work): runs/<scenario>/seed-S (deleted once labeled, unless
// kept) and stage/ (a dataset folder of per-run shards and per-run mining counts, unit-info/unit-N.json). The
// final units are linked from stage/ into OUT and finalized; then OUT/mining.json and mining.md are written.
//
// Split over a cluster (scripts/slurm/): stage_sumo_unit simulates and stages one unit alone into
// work/units/unit-N/ (its own runs and stage folder: array tasks on other nodes never share a folder, a lock or a
// temporary), and a build with `simulate` off (the merge) takes those units into stage/ (each shard verified by its
// checksum), simulates nothing, and finalizes: the same bytes as the local build, which takes them too.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/pipeline/dataset_build.hpp"
#include "actseq/sim/noise.hpp"
#include "actseq/studies/sumo_run_plan.hpp"

namespace actseq::studies {

struct SumoBuildOptions {
  std::vector<std::filesystem::path> scenarios;
  std::uint64_t train_samples = 0;  // N: the build stops at the first round end with at least N train samples
  std::uint64_t first_seed = 1;
  SplitPattern split;
  std::optional<double> duration_s;  // default: each scenario's
  // Recording noise (DESIGN.md's detector model). Of noise.driver only `enabled` is read: the driver behaviour's
  // parameters are each scenario's own `driver_behaviour` (its defaults where it has none), as in `sim run`.
  sim::NoiseParams noise;
  pipeline::SampleParams sample;  // window.stride_steps = the stride of windows per vehicle
  pipeline::MiningRule mining;
  std::filesystem::path out;       // locked while the build runs (FolderLock): a second build into it is refused
  std::filesystem::path work_dir;  // empty: OUT/.work
  unsigned jobs = 2;               // simulations at once
  unsigned threads = 0;            // labeling threads (0: all cores)
  bool keep_work = false;          // keep run folders and the stage after a successful build
  std::uint32_t max_runs = 5000;   // per scenario: guards against a scenario that never yields N samples
  bool quiet = false;              // no messages from the simulation batches
  // Off: the merge of units staged alone (stage_sumo_unit); a unit the build needs and nobody staged is a
  // ConfigError naming the units to run (in sbatch --array syntax), never simulated here.
  bool simulate = true;

  void validate() const;  // throws ConfigError
};

// The effect of the mining rule on one split.
struct MiningCounts {
  std::uint64_t runs = 0;
  std::uint64_t windows = 0;              // candidate windows
  std::uint64_t excluded = 0;             // skipped, no SUMO truth, or not labelable (the dataset's excluded counts)
  std::uint64_t labelable = 0;            // windows the labeler labeled
  std::uint64_t kept_maneuver = 0;        // with a turn or lane change: always kept
  std::uint64_t kept_cruise = 0;          // pure cruise, kept by the seeded fraction
  std::uint64_t mined_out = 0;            // pure cruise, not kept
  pipeline::ActionCounts labeler_all{};   // future steps of every labelable window: the shares without mining
  pipeline::ActionCounts labeler_kept{};  // future steps of the samples: the shares with mining (Table I)
  pipeline::ActionCounts truth_kept{};    // SUMO truth of the samples' future steps

  void merge(const MiningCounts& other);
};

struct SumoBuildReport {
  data::Manifest manifest;
  std::uint32_t units = 0;                     // runs in the dataset (all scenarios)
  std::uint32_t runs_labeled = 0;              // in this session
  std::uint32_t runs_imported = 0;             // staged alone (stage_sumo_unit) and taken into the stage now
  std::uint32_t runs_beyond = 0;               // staged runs past the last round (a resumed build with a smaller N)
  std::uint64_t samples_written = 0;           // in this session
  std::map<std::string, MiningCounts> mining;  // per split
  std::vector<std::string> scenario_names;
  double seconds = 0;
  double simulate_seconds = 0;  // this session, wall time spent waiting for simulations
  double label_seconds = 0;     // this session, wall time labeling and writing shards
  bool already_built = false;   // OUT held this very build: nothing done
};

SumoBuildReport build_sumo_dataset(const SumoBuildOptions& options,
                                   const pipeline::BuildProgressCallback& progress = {});
// The same build for a caller that already holds OUT's FolderLock (run_sumo_build: its report and stats are written
// under the lock too).
SumoBuildReport build_sumo_dataset_in_locked_folder(const SumoBuildOptions& options,
                                                    const pipeline::BuildProgressCallback& progress = {});

// One unit of a build staged alone, as a Slurm array task does: its run simulated (one process) and labeled into
// work/units/unit-N/, locked while it runs; a unit staged there already is left as it is. OUT is not locked, read
// only to refuse a finished build with other options; the merge (simulate off) or a local build finalizes it.
struct SumoUnitReport {
  data::BuildUnit unit;
  std::string scenario;
  std::uint64_t seed = 0;
  std::string split;
  std::uint64_t samples = 0;
  bool already_staged = false;
  std::filesystem::path folder;  // work/units/unit-N
};
SumoUnitReport stage_sumo_unit(const SumoBuildOptions& options, data::BuildUnit unit);
// The units of rounds 0 .. rounds - 1 (what an array submits first): "0-29" for 3 scenarios of the 8,1,1 pattern.
std::string units_of_rounds(const SumoBuildOptions& options, std::uint32_t rounds);

// mining.md: per split, windows kept and mined out, label shares without and with mining, and truth shares.
std::string format_mining_markdown(const std::map<std::string, MiningCounts>& mining);
// Reads OUT/mining.json back (for a build that was already complete).
std::map<std::string, MiningCounts> read_mining_json(const std::filesystem::path& path);

}  // namespace actseq::studies
