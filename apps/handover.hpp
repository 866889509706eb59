// The light `actseq` and its heavy siblings: the router that finds, in the command table, the heavy binary that runs
// argv's command, and the hand-over that replaces the light process by that binary beside it (execv, same argv).
#pragma once

#include <CLI/CLI.hpp>

#include "command_table.hpp"

// A heavy binary's identity, embedded by its main file (ACTSEQ_BINARY_SIGNATURE("actseq-sim")) and looked for in the
// file before the light actseq hands a command over to it: another program under that name (an older build's
// actseq-torch, a stray script) is refused by name instead of being run with actseq's argv (issue 24 class 6).
#define ACTSEQ_SIGNATURE_PREFIX "actseq binary signature: "
#define ACTSEQ_BINARY_SIGNATURE(file) \
  extern "C" [[gnu::used]] const char actseq_binary_signature[] = ACTSEQ_SIGNATURE_PREFIX file "\n"

namespace actseq::cli {

// The row of a heavy binary that runs argv's command (sim ..., train, predict, eval --model, dataset build --sumo,
// replay), or null for a light command (eval without --model too).
const CommandRow* heavy_row_for(int argc, char** argv);

// Whether this process was started by a hand-over (the marker in its environment, removed at the first call so that
// no child inherits it). Every binary calls it first; a light binary started by a hand-over refuses to hand over
// again (exit 2) instead of starting itself in a loop.
bool arrived_by_handover();

// If argv names a command of a heavy binary, execv()s that binary from the folder of /proc/self/exe with the same argv
// and never returns; throws ConfigError (exit code 2) naming what to build when it is missing. Returns normally for
// the light commands.
void hand_over_heavy_command(int argc, char** argv);

// The entry of `actseq --help` for a heavy command (`row`: a whole command of another binary, e.g. sim, train). Parsing
// never reaches it because hand_over_heavy_command runs first; if it did, it hands over too.
void add_handover_entry(CLI::App& app, const CommandRow& row, int argc, char** argv);

}  // namespace actseq::cli
