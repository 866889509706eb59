// What every actseq binary's main does: register its rows of the command table, parse, run the command, and map
// every error to one line on stderr and an exit code.
#pragma once

#include <exception>
#include <optional>
#include <string>

#include "command_table.hpp"

namespace actseq::cli {

// An external engine's exception (LibTorch's c10::Error) as one line naming the engine, or nullopt for an exception
// it does not know.
using ExternalErrorMessage = std::optional<std::string> (*)(const std::exception_ptr&);

// The whole of `main` for binary `self`. The light binary first hands a heavy command over (handover.hpp) and lists
// the heavy commands in its help. `external` names the engine errors this binary links (exit 7, one line).
int run_main(Binary self, int argc, char** argv, ExternalErrorMessage external = nullptr);

}  // namespace actseq::cli
