// actseq tracks ... commands (in progress).
#include "commands.hpp"

namespace actseq::cli {

void register_tracks_commands(CLI::App& app) { (void)app; }

}  // namespace actseq::cli
