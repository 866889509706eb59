// actseq dataset build (the light actseq): a dataset from Argoverse files or from track CSV files on any map. `dataset
// build --sumo` is actseq-sim's (cmd_dataset_build_sumo.cpp), handed over before parsing.
#include <fmt/format.h>

#include <memory>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "command_table.hpp"
#include "commands.hpp"
#include "dataset_build_args.hpp"

namespace actseq::cli {

namespace {

// Why --sumo is not run here, if the hand-over ever let it through.
std::string no_sumo_here() {
  const BinaryInfo& sim = binary_info(Binary::sim);
  if (sim.built) return fmt::format("dataset build --sumo is run by {}, not by this binary", sim.file);
  return std::string(sim.missing_reason) +
         ": dataset build --sumo is not available; build from Argoverse files with --argoverse ROOT --maps MAPDIR or "
         "from track files with --tracks CSV... --map MAP";
}

void run_build(const BuildArgs& args) {
  require_one_source(args);
  IoPaths paths;
  add_input_paths(paths, args);
  add_output_path(paths, args);
  paths.check();
  if (args.tracks.empty())
    build_argoverse(args);
  else
    build_tracks(args);
}

}  // namespace

void register_dataset_build_command(CLI::App& build) {
  auto args = std::make_shared<BuildArgs>();
  add_argoverse_option(build, *args);
  add_tracks_options(build, *args);
  build.add_flag_callback(
      "--sumo", [] { throw ConfigError(no_sumo_here()); }, "Build from SUMO simulations (run by actseq-sim)");
  add_output_options(build, *args);
  add_sample_options(build, *args);
  add_threads_option(build, *args);
  add_quiet_option(build, *args);
  build.footer(std::string(kArgoverseBuildExample) + "\n" + kTracksBuildExample);
  build.callback([args] { run_build(*args); });
}

}  // namespace actseq::cli
