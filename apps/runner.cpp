// The command line behind every actseq binary: the command table's rows of this binary, parsed by CLI11 (subcommand
// callbacks run inside parse), errors mapped to exit codes.
#include "runner.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"
#include "actseq/core/process_tuning.hpp"
#include "handover.hpp"

namespace actseq::cli {
namespace {

// Exit codes beyond actseq::Error's (error.hpp: 1 check failed, 2 usage, 3 input, 4 id, 5 geometry, 6 I/O,
// 7 external engine); README "Command line" lists them all.
constexpr int kUsageExit = 2;
constexpr int kOutOfMemoryExit = 8;
constexpr int kInternalExit = 10;
constexpr int kJsonInvalidUtf8 = 316;  // nlohmann::json::type_error id of a string that is not UTF-8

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

// The rows of `self`, in table order; the light binary also lists every whole command of a heavy binary.
void register_commands(CLI::App& app, Binary self, int argc, char** argv) {
  for (const CommandRow& row : command_table()) {
    if (row.binary != self) {
      if (self == Binary::light && row.subcommand.empty() && is_handed_over(row) && row.selector.empty())
        add_handover_entry(app, row, argc, argv);
      continue;
    }
    if (!row.registration)  // the table names a binary whose CMake line lacks the command's file
      throw InternalError(fmt::format("command {}{}{}: its cmd_*.cpp is not linked into {}", row.group,
                                      row.subcommand.empty() ? "" : " ", row.subcommand, binary_info(self).file));
    CLI::App* parent = row.subcommand.empty() ? &app : app.get_subcommand(std::string(row.group));
    row.registration(*parent->add_subcommand(std::string(row.name()), std::string(row.description)));
  }
}

// An empty value ("--out ''") is a slip of the shell, never a way to say "none": it is refused by name before any
// work, for every option that takes a value (an empty --out used to stage in the working folder and fail late).
void refuse_empty_values(CLI::App& app) {
  const CLI::Validator non_empty(
      [](std::string& value) {
        return value.empty() ? std::string("an empty value: give one, or leave the option out") : std::string();
      },
      "", "non-empty");
  for (CLI::Option* option : app.get_options())
    if (option->get_expected_min() > 0 && option->get_type_size_min() > 0) option->check(non_empty);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) refuse_empty_values(*sub);
}

int run(Binary self, int argc, char** argv, ExternalErrorMessage external) {
  arrived_by_handover();  // reads and clears the hand-over marker before anything can start a child
  if (self == Binary::light) {
    try {
      hand_over_heavy_command(argc, argv);  // returns only for a light command
    } catch (const actseq::Error& e) {
      return report_error(e.what(), e.exit_code(), e.kind());
    }
  }
  CLI::App app{
      "actseq: action-sequence labels and predictions for vehicles in urban traffic.\n"
      "Labels trajectories with cruise (c), turn left/right (tl/tr) and lane change left/right (ll/lr)\n"
      "from an HD lane graph, and measures the labeler against SUMO ground truth."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "actseq 0.1.0");
  try {
    register_commands(app, self, argc, argv);
    refuse_empty_values(app);
    app.footer(kErrorFooter);  // after the commands: a subcommand created later would inherit it
    app.parse(argc, argv);     // subcommand callbacks run inside parse
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    return report_error(fmt::format("{} (see actseq --help)", e.what()), kUsageExit);
  } catch (const actseq::Error& e) {
    return report_error(e.what(), e.exit_code(), e.kind());
  } catch (const std::filesystem::filesystem_error& e) {
    return report_error(e.what(), actseq::IoError("").exit_code());
  } catch (const std::bad_alloc&) {
    return report_error("out of memory (an input or option too large for this machine?)", kOutOfMemoryExit);
  } catch (const nlohmann::json::type_error& e) {
    // JSON strings are UTF-8: a path with a byte like 0xff cannot be recorded in a JSON output (#24 class 6).
    if (e.id == kJsonInvalidUtf8)
      return report_error(fmt::format("a value to be written into a JSON file is not valid UTF-8 (a path with a byte "
                                      "such as \\xff?), which JSON cannot hold: rename it ({})",
                                      e.what()),
                          kUsageExit);
    return report_error(e.what(), kInternalExit, "internal error");
  } catch (const std::exception& e) {
    if (external)
      if (const std::optional<std::string> engine = external(std::current_exception()))
        return report_error(*engine, actseq::ExternalError("").exit_code());
    return report_error(e.what(), kInternalExit, "internal error");
  }
  return 0;
}

}  // namespace

int run_main(Binary self, int argc, char** argv, ExternalErrorMessage external) {
  actseq::tune_process_for_batches();  // allocator and BLAS threads for batch work: measured 2.5-3x faster
  try {
    // Under ulimit -v OpenBLAS would retry a buffer it cannot map forever: exit 8 at once instead (#24 class 5).
    if (const std::optional<std::string> shortfall = actseq::blas_address_space_shortfall())
      return report_error("out of memory: " + *shortfall, kOutOfMemoryExit);
    return run(self, argc, argv, external);
  } catch (...) {  // only when reporting an error failed itself (e.g. out of memory while formatting it)
    std::fputs("actseq: internal error: an error could not be reported\n", stderr);
    return kInternalExit;
  }
}

}  // namespace actseq::cli
