// actseq map ... commands (in progress).
#include "commands.hpp"

namespace actseq::cli {

void register_map_commands(CLI::App& app) { (void)app; }

}  // namespace actseq::cli
