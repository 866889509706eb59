// The actseq command line: parse, validate, call a module, map errors to exit codes.
#include <CLI/CLI.hpp>
#include <iostream>

#include "actseq/core/error.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "actseq: action-sequence labels and predictions for vehicles in urban traffic.\n"
      "Labels trajectories with cruise (c), turn left/right (tl/tr) and lane change left/right (ll/lr)\n"
      "from an HD lane graph, and measures the labeler against SUMO ground truth."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "actseq 0.1.0");
  actseq::cli::register_map_commands(app);
  actseq::cli::register_tracks_commands(app);
  actseq::cli::register_dataset_commands(app);
#ifdef ACTSEQ_HAVE_LABELER
  actseq::cli::register_label_command(app);
#endif
#ifdef ACTSEQ_HAVE_SIM
  actseq::cli::register_sim_commands(app);
#endif
#ifdef ACTSEQ_HAVE_PIPELINE
  actseq::cli::register_check_labeler_command(app);
  actseq::cli::register_dataset_build_commands(app);  // after dataset and sim: adds to both groups
#endif
  try {
    app.parse(argc, argv);  // subcommand callbacks run inside parse
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const actseq::Error& e) {
    std::cerr << "actseq: error: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "actseq: internal error: " << e.what() << "\n";
    return 10;
  }
  return 0;
}
