// Running SUMO's command-line tools (netconvert, netgenerate, randomTrips.py) as child processes, no shell.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace actseq::sim::detail {

// SUMO_HOME from the environment; if unset, sets it to the installed SUMO data folder and returns that
// (without it SUMO tools try to fetch XML schemas from the network).
std::filesystem::path ensure_sumo_home();

// The first `max_messages` "Error: ..." messages of a SUMO log, each with its continuation lines, joined by "; "
// (the first error is the cause; later ones are often consequences). Empty if there is none.
std::string sumo_errors(const std::filesystem::path& log_file, std::size_t max_messages = 3);

// Runs argv[0] (looked up on PATH) with stdout and stderr appended to `log_file`. Throws ExternalError naming the
// tool, its exit status and its last error line if it cannot start or exits non-zero.
void run_tool(const std::vector<std::string>& argv, const std::filesystem::path& log_file);

}  // namespace actseq::sim::detail
