// A SUMO world in full Argoverse 1 forecasting layout, so the Argoverse path runs end to end on data whose truth
// is known: `actseq sim export-argoverse`.
//
//   ROOT/train/data/<n>.csv      5 s windows (20 observed + 30 future steps) of noisy recordings, one AGENT each
//   ROOT/val/data/<n>.csv        the same, from other simulation runs
//   ROOT/test_obs/data/<n>.csv   2 s files (the observed part only), from yet other runs
//   ROOT/<split>/agent_truth.csv FILE,TRACK_ID,T0,LABELABLE,ACTIONS: SUMO's action of the AGENT at each of the 50
//                                window steps (space separated c/tl/tr/ll/lr; empty when SUMO cannot label it)
//   ROOT/map_files/pruned_argoverse_<CITY>_<SEED>_vector_map.xml  the run's network, Argoverse 1 XML
//   ROOT/export.json             scenario, seeds per split, counts (written last)
//
// Every simulation run is its own "city" (its network is rotated by a per-run angle): CITY is the scenario name's
// letters in upper case followed by the seed in letters (A = 0 ... Z = 25, BA = 26, ...), since Argoverse city
// codes are letters only: grid_town seed 3 -> GRIDTOWND.
//
// Windows: per vehicle, candidate t0s with `window.stride_steps` (default 50: windows do not overlap), kept when
// the noisy AGENT track covers them without a gap over max_gap_s. Other vehicles: every recorded track with a
// sample in the window within `radius_m` of the AGENT's last observed position; the nearest one that covers the
// whole window is typed AV (Argoverse's recording car), the rest OTHERS. Files are numbered from 1 per split in
// (run, vehicle, t0) order. AV1 maps know no u-turns (written as NONE) and no widths.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "actseq/data/window.hpp"
#include "actseq/sim/noise.hpp"

namespace actseq::studies {

struct ArgoverseExportOptions {
  std::filesystem::path scenario;
  std::filesystem::path out;
  std::vector<std::uint64_t> train_seeds{1};
  std::vector<std::uint64_t> val_seeds;
  std::vector<std::uint64_t> test_seeds;  // test_obs
  std::optional<double> duration_s;
  sim::NoiseParams noise;  // of noise.driver only `enabled`: the parameters are the scenario's driver_behaviour
  data::WindowSpec window = [] {
    data::WindowSpec w;
    w.stride_steps = 50;
    return w;
  }();
  double radius_m = 50.0;
  std::size_t max_files_per_run = 0;  // 0: every window
  std::filesystem::path work_dir;     // simulation runs; empty: ROOT/.runs
  unsigned jobs = 2;
  bool keep_runs = false;
  bool quiet = false;

  void validate() const;  // throws ConfigError (also for a seed in two splits)
};

struct ArgoverseExportReport {
  std::map<std::string, std::uint64_t> files;                    // per split folder
  std::map<std::string, std::uint64_t> agent_truth_unlabelable;  // files whose AGENT SUMO cannot label
  std::vector<std::string> map_files;
  std::uint64_t windows_skipped = 0;  // candidate windows with a gap in the noisy AGENT track
};

// ROOT (options.out) is written beside itself and swapped in whole at the end: nothing of an older ROOT survives, and
// a failed export leaves it as it was. ConfigError before any simulation for bad options or a ROOT that is or holds
// the scenario file.
ArgoverseExportReport export_argoverse(const ArgoverseExportOptions& options);

// "grid_town", 3 -> "GRIDTOWND" (see above).
std::string argoverse_city_code(const std::string& scenario_name, std::uint64_t seed);

}  // namespace actseq::studies
