// Child processes for SUMO's tools: fork + exec with output to a log file, so no shell ever parses a path; the
// tools die with actseq (child_process.hpp).
#include "external_tool.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/sim/child_process.hpp"

namespace actseq::sim::detail {

std::filesystem::path ensure_sumo_home() {
  if (const char* home = std::getenv("SUMO_HOME"); home != nullptr && *home != '\0') return home;
  ::setenv("SUMO_HOME", ACTSEQ_DEFAULT_SUMO_HOME, 0);
  return ACTSEQ_DEFAULT_SUMO_HOME;
}

std::string sumo_errors(const std::filesystem::path& log_file, std::size_t max_messages) {
  std::ifstream in(log_file);
  std::string line;
  std::vector<std::string> messages;
  bool in_error = false;
  while (std::getline(in, line)) {
    if (line.starts_with("Error: ")) {
      messages.push_back(line.substr(7));
      in_error = true;
    } else if (in_error && !line.empty() && line.front() == ' ') {
      messages.back() += ' ';
      messages.back() += line.substr(line.find_first_not_of(' '));  // SUMO indents the continuation of a message
    } else {
      in_error = false;
    }
  }
  std::string joined;
  for (std::size_t i = 0; i < messages.size() && i < max_messages; ++i) {
    if (!joined.empty()) joined += "; ";
    joined += messages[i];
  }
  return joined;
}

namespace {

std::string last_line(const std::filesystem::path& log_file) {
  std::ifstream in(log_file);
  std::string line;
  std::string last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

}  // namespace

void run_tool(const std::vector<std::string>& argv, const std::filesystem::path& log_file) {
  if (argv.empty()) throw ConfigError("run_tool: empty command line");
  const std::string& tool = argv.front();
  const std::string log = log_file.string();
  pid_t pid = 0;
  try {
    pid = spawn_program(argv, log_file);
  } catch (const ExternalError& e) {
    throw ExternalError(fmt::format("{} (is SUMO installed? Debian packages sumo and sumo-tools)", e.what()));
  }
  const int status = wait_child(pid);
  // SUMO's tools exit 0 with their output cut short on a full disk, and the next reader then called it malformed
  // XML (issue 24 class 6): a full file system after the tool is the cause, whatever the tool said.
  if (const std::string full = file_system_full_or_read_only(log_file.parent_path()); !full.empty())
    throw IoError(
        fmt::format("{} could not write its output into {}: {}", tool, log_file.parent_path().string(), full));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;

  std::string why = sumo_errors(log_file);
  if (why.empty()) why = last_line(log_file);  // Python tools end with their exception, not "Error: "
  why = why.empty() ? fmt::format("see {}", log) : fmt::format("{} (log: {})", why, log);
  const std::string how = describe_wait_status(status);
  throw ExternalError(fmt::format("{} failed ({}): {}", tool, how, why));
}

}  // namespace actseq::sim::detail
