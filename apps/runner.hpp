// What every actseq binary's main does: register its rows of the command table, parse, run the command, and map
// every error to one line on stderr and an exit code.
#pragma once

#include "command_table.hpp"

namespace actseq::cli {

// The whole of `main` for binary `self`. The light binary first hands a heavy command over (handover.hpp) and lists
// the heavy commands in its help.
int run_main(Binary self, int argc, char** argv);

}  // namespace actseq::cli
