// The one table of actseq's commands: which binary runs each one, its words and description, and the function that
// declares its options. The light `actseq` routes by it (handover.hpp) and lists the heavy commands from it; every
// binary's main registers its own rows from it (runner.hpp). A new command = its cmd_*.cpp, a row here, a CMake line.
#pragma once

#include <CLI/CLI.hpp>
#include <span>
#include <string_view>

namespace actseq::cli {

// The binaries of actseq: the light one links neither libsumo nor LibTorch (it starts in milliseconds) and hands the
// heavy commands over to the binary beside it that runs them.
enum class Binary { light, sim, torch, replay };

struct BinaryInfo {
  std::string_view file;            // the executable beside the light actseq, and the CMake target that builds it
  bool built;                       // this build tree has the target (the modules it needs are on)
  std::string_view missing_reason;  // why it is not built
  std::string_view configure_flag;  // what turns it on
};

const BinaryInfo& binary_info(Binary binary);

// Declares a command's options and callback on `command`, which the runner created with the row's name and
// description (and, for a row with a subcommand, inside its group).
using Registration = void (*)(CLI::App& command);

struct CommandRow {
  std::string_view group;       // the first word: "map", "sim", "eval"
  std::string_view subcommand;  // a second word this row adds to its group ("build", "check-labeler"), or empty
  // An option that sends the command to this row's binary ("--sumo", "--model"): the same words without it are
  // another row's, of the light binary. Empty: the words alone decide.
  std::string_view selector;
  Binary binary;
  std::string_view description;
  Registration registration;  // null in every binary but the row's own (commands.hpp)

  std::string_view name() const { return subcommand.empty() ? group : subcommand; }
};

// Every row, in the order of `--help`: a group's row comes before the rows that add to it.
std::span<const CommandRow> command_table();

// Whether the light actseq hands `row`'s words over to the row's binary: every row of a heavy binary but one that only
// repeats a light command there (actseq-sim's dataset group, which dataset build --sumo joins).
bool is_handed_over(const CommandRow& row);

}  // namespace actseq::cli
