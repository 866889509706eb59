// The children registry and the signal forwarding behind fork_child / spawn_program.
#include "actseq/sim/child_process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"

extern char** environ;

namespace actseq::sim {

namespace {

// The live children of this process, read by the signal handler: lock-free atomics only (async-signal-safe).
// More slots than anyone may run at once (run batches cap their jobs well below).
constexpr std::size_t kMaxChildren = 1024;
std::array<std::atomic<pid_t>, kMaxChildren> live_children{};
static_assert(std::atomic<pid_t>::is_always_lock_free);

constexpr std::array<int, 3> kForwardedSignals = {SIGTERM, SIGINT, SIGHUP};

// Set by the handler before it forwards: the process is going down, and no thread may act on a child's death (a
// "simulation failed" error racing the handler would replace the signal's exit code with its own).
std::atomic<int> terminating_signal{0};

[[noreturn]] void wait_for_the_end() {
  while (true) ::pause();  // the handler's raise() ends every thread
}

void remember(pid_t pid) {
  for (auto& slot : live_children) {
    pid_t empty = 0;
    if (slot.compare_exchange_strong(empty, pid)) return;
  }
  // Unreachable with the callers' limits; the child still dies with us through its parent-death signal.
}

void forget(pid_t pid) {
  for (auto& slot : live_children) {
    pid_t expected = pid;
    if (slot.compare_exchange_strong(expected, 0)) return;
  }
}

// A forked child starts with its parent's list: its siblings are not its children.
void forget_all() {
  for (auto& slot : live_children) slot.store(0);
}

// Forward, wait, then die of the same signal with the default action (a shell sees 128 + signo). SA_RESETHAND has
// already restored the default action: a second signal during the wait ends this process at once.
extern "C" void forward_signal_to_children(int signo) {
  terminating_signal.store(signo);
  for (auto& slot : live_children)
    if (const pid_t pid = slot.load(); pid > 0) ::kill(pid, signo);
  for (auto& slot : live_children) {
    const pid_t pid = slot.load();
    if (pid <= 0) continue;
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
  }
  ::raise(signo);
}

// Installed before each child (a few sigaction calls), only where the signal still has its default action: an
// ignored SIGHUP under nohup stays ignored, a handler of the embedding program stays.
void install_forwarding() {
  for (const int signo : kForwardedSignals) {
    struct sigaction current {};
    if (::sigaction(signo, nullptr, &current) != 0 || current.sa_handler != SIG_DFL) continue;
    struct sigaction forward {};
    forward.sa_handler = forward_signal_to_children;
    sigemptyset(&forward.sa_mask);
    forward.sa_flags = SA_RESETHAND | SA_NODEFER | SA_RESTART;
    ::sigaction(signo, &forward, nullptr);
  }
}

// In a new child, before anything else: die when the parent (thread) does, even if the parent is SIGKILLed.
void die_with_parent(pid_t parent) {
  forget_all();
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(128 + SIGTERM);  // the parent died before prctl took effect
}

// stdin from /dev/null; stdout and stderr appended to the log (async-signal-safe calls only).
void redirect_output(const char* log_file) {
  const int in = ::open("/dev/null", O_RDONLY);
  if (in >= 0) {
    ::dup2(in, STDIN_FILENO);
    if (in != STDIN_FILENO) ::close(in);
  }
  const int log = ::open(log_file, O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (log < 0) return;  // output then stays where the parent's goes
  ::dup2(log, STDOUT_FILENO);
  ::dup2(log, STDERR_FILENO);
  if (log != STDOUT_FILENO && log != STDERR_FILENO) ::close(log);
}

void flush_stdio() {
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
}

std::string find_on_path(const std::string& program) {
  if (program.find('/') != std::string::npos) return ::access(program.c_str(), X_OK) == 0 ? program : "";
  const char* path = std::getenv("PATH");
  std::string_view dirs = path != nullptr && *path != '\0' ? path : "/usr/local/bin:/usr/bin:/bin";
  while (true) {
    const std::size_t colon = dirs.find(':');
    const std::string_view dir = dirs.substr(0, colon);
    std::string candidate = fmt::format("{}/{}", dir.empty() ? "." : dir, program);
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    if (colon == std::string_view::npos) return "";
    dirs.remove_prefix(colon + 1);
  }
}

}  // namespace

pid_t fork_child(const std::function<int()>& body, const std::filesystem::path& log_file,
                 const std::filesystem::path& error_file) {
  install_forwarding();
  if (terminating_signal.load() != 0) wait_for_the_end();
  const std::string log = log_file.string();
  const pid_t parent = ::getpid();
  flush_stdio();
  const pid_t pid = ::fork();
  if (pid < 0) throw ExternalError(fmt::format("cannot start a child process: {}", std::strerror(errno)));
  if (pid > 0) {
    remember(pid);
    return pid;
  }
  die_with_parent(parent);
  redirect_output(log.c_str());
  int code = 10;
  std::string error;
  const char* kind = "error";
  try {
    code = body();
  } catch (const Error& e) {
    error = e.what();
    code = e.exit_code();
    kind = e.kind();
  } catch (const std::exception& e) {
    error = fmt::format("internal error: {}", e.what());  // the parent's message names the kind too
    kind = nullptr;
  } catch (...) {
    error = "internal error: unknown exception";
    kind = nullptr;
  }
  if (!error.empty()) {
    error = one_line(error);
    if (kind)
      std::fprintf(stderr, "actseq: %s: %s\n", kind, error.c_str());
    else
      std::fprintf(stderr, "actseq: %s\n", error.c_str());
    std::ofstream(error_file) << error << '\n';
  }
  flush_stdio();
  ::_exit(code);  // never return into the parent's code, nor run its atexit handlers and static destructors
}

pid_t spawn_program(const std::vector<std::string>& argv, const std::filesystem::path& log_file) {
  if (argv.empty()) throw ConfigError("spawn_program: empty command line");
  const std::string program = find_on_path(argv.front());
  if (program.empty())
    throw ExternalError(fmt::format("cannot run {}: not found on PATH or not executable", argv.front()));
  std::vector<char*> c_argv;
  c_argv.reserve(argv.size() + 1);
  for (const std::string& arg : argv) c_argv.push_back(const_cast<char*>(arg.c_str()));
  c_argv.push_back(nullptr);
  const std::string log = log_file.string();

  install_forwarding();
  if (terminating_signal.load() != 0) wait_for_the_end();
  const pid_t parent = ::getpid();
  flush_stdio();
  const pid_t pid = ::fork();
  if (pid < 0) throw ExternalError(fmt::format("cannot start {}: {}", argv.front(), std::strerror(errno)));
  if (pid > 0) {
    remember(pid);
    return pid;
  }
  // Between fork and exec: async-signal-safe calls only (the parent may have other threads).
  die_with_parent(parent);
  redirect_output(log.c_str());
  ::execve(program.c_str(), c_argv.data(), environ);
  ::_exit(127);  // as a shell does for a program it cannot execute
}

int wait_child(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno == EINTR) continue;
    if (terminating_signal.load() != 0) wait_for_the_end();  // the handler reaped it
    const int error = errno;
    forget(pid);
    throw ExternalError(fmt::format("waiting for child process {} failed: {}", pid, std::strerror(error)));
  }
  if (terminating_signal.load() != 0) wait_for_the_end();
  forget(pid);
  return status;
}

std::string describe_wait_status(int status) {
  if (WIFEXITED(status)) return fmt::format("exit status {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return fmt::format("killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  return fmt::format("wait status {}", status);
}

}  // namespace actseq::sim
