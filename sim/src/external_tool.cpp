// Child processes for SUMO's tools: posix_spawnp with output to a log file, so no shell ever parses a path.
#include "external_tool.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <vector>

#include "actseq/core/error.hpp"

extern char** environ;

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

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::string log = log_file.string();
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);

  std::vector<char*> c_argv;
  c_argv.reserve(argv.size() + 1);
  for (const std::string& arg : argv) c_argv.push_back(const_cast<char*>(arg.c_str()));
  c_argv.push_back(nullptr);

  pid_t pid = 0;
  const int spawn_error = posix_spawnp(&pid, tool.c_str(), &actions, nullptr, c_argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_error != 0)
    throw ExternalError(fmt::format("cannot run {}: {} (is SUMO installed? Debian packages sumo and sumo-tools)", tool,
                                    std::strerror(spawn_error)));

  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw ExternalError(fmt::format("waiting for {} failed: {}", tool, std::strerror(errno)));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;

  std::string why = sumo_errors(log_file);
  if (why.empty()) why = last_line(log_file);  // Python tools end with their exception, not "Error: "
  why = why.empty() ? fmt::format("see {}", log) : fmt::format("{} (log: {})", why, log);
  const std::string how = WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                            : fmt::format("signal {}", WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  throw ExternalError(fmt::format("{} failed ({}): {}", tool, how, why));
}

}  // namespace actseq::sim::detail
