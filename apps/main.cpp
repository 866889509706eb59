// The actseq command line: parse, validate, call a module, map errors to exit codes.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <string_view>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"
#include "commands.hpp"
#include "handover.hpp"

namespace {

// Exit codes beyond actseq::Error's (error.hpp: 1 check failed, 2 usage, 3 input, 4 id, 5 geometry, 6 I/O,
// 7 external engine); README "Command line" lists them all.
constexpr int kUsageExit = 2;
constexpr int kOutOfMemoryExit = 8;
constexpr int kInternalExit = 10;

constexpr const char* kErrorFooter =
    "Errors: one line on stderr, \"actseq: error: <what>\" (values quoted, control bytes escaped), and an exit code:\n"
    "  0 done, 1 a check failed (dataset check), 2 bad usage, option or parameter, 3 malformed input file,\n"
    "  4 unknown id, 5 bad geometry, 6 file system (cannot read or write), 7 external engine (SUMO, LibTorch,\n"
    "  OpenCV), 8 out of memory, 10 internal error (a bug: please report it), 128+N stopped by signal N.\n"
    "Outputs never replace inputs; files are written atomically; a FIFO or device output is written directly.";

// The one error format of actseq: a single line, whatever bytes the message echoes.
int report_error(std::string_view what, int exit_code, std::string_view kind = "error") {
  std::cerr << "actseq: " << kind << ": " << actseq::one_line(what) << "\n";
  return exit_code;
}

// The command line behind main(): every error it can raise becomes one line and an exit code here.
int run(int argc, char** argv) {
#if !defined(ACTSEQ_CLI_SIM_BINARY) && !defined(ACTSEQ_CLI_TORCH_BINARY) && !defined(ACTSEQ_CLI_REPLAY_BINARY)
  try {
    actseq::cli::hand_over_heavy_command(argc, argv);  // returns only for a light command
  } catch (const actseq::Error& e) {
    return report_error(e.what(), e.exit_code(), e.kind());
  }
#endif
  CLI::App app{
      "actseq: action-sequence labels and predictions for vehicles in urban traffic.\n"
      "Labels trajectories with cruise (c), turn left/right (tl/tr) and lane change left/right (ll/lr)\n"
      "from an HD lane graph, and measures the labeler against SUMO ground truth."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "actseq 0.1.0");
#if defined(ACTSEQ_CLI_SIM_BINARY)  // actseq-sim: the SUMO commands, handed over by actseq (handover.hpp)
  actseq::cli::register_dataset_commands(app);
  actseq::cli::register_sim_commands(app);
  actseq::cli::register_check_labeler_command(app);
  actseq::cli::register_dataset_build_commands(app);    // after dataset: adds to its group
  actseq::cli::register_export_argoverse_command(app);  // after sim and check-labeler: adds to the sim group
#elif defined(ACTSEQ_CLI_TORCH_BINARY)                  // actseq-torch: the LibTorch commands
  actseq::cli::register_train_commands(app);
  actseq::cli::register_eval_command(app);  // for eval --model; the light actseq runs the other sources
#elif defined(ACTSEQ_CLI_REPLAY_BINARY)                 // actseq-replay: SUMO and LibTorch in one process
  actseq::cli::register_replay_command(app);
#else  // the light actseq: links neither libsumo nor LibTorch, lists the heavy commands and hands them over
  actseq::cli::register_map_commands(app);
  actseq::cli::register_tracks_commands(app);
  actseq::cli::register_dataset_commands(app);
#ifdef ACTSEQ_HAVE_RASTER
  actseq::cli::register_raster_command(app);
#endif
#ifdef ACTSEQ_HAVE_LABELER
  actseq::cli::register_label_command(app);
#endif
  actseq::cli::register_sim_handover(app, argc, argv);
#ifdef ACTSEQ_HAVE_PIPELINE
  actseq::cli::register_dataset_build_commands(app);  // after dataset: adds to its group
  actseq::cli::register_eval_command(app);
  actseq::cli::register_baseline_command(app);
#endif
  actseq::cli::register_torch_handover(app, argc, argv);
  actseq::cli::register_replay_handover(app, argc, argv);
#endif
  app.footer(kErrorFooter);
  try {
    app.parse(argc, argv);  // subcommand callbacks run inside parse
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    return report_error(fmt::format("{} (see actseq --help)", e.what()), kUsageExit);
  } catch (const actseq::Error& e) {
    return report_error(e.what(), e.exit_code(), e.kind());
  } catch (const std::filesystem::filesystem_error& e) {
    return report_error(e.what(), actseq::IoError("").exit_code());
  } catch (const std::bad_alloc&) {
    return report_error("out of memory (an input or option too large for this machine?)", kOutOfMemoryExit);
  } catch (const std::exception& e) {
    return report_error(e.what(), kInternalExit, "internal error");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (...) {  // only when reporting an error failed itself (e.g. out of memory while formatting it)
    std::fputs("actseq: internal error: an error could not be reported\n", stderr);
    return kInternalExit;
  }
}
