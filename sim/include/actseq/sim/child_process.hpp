// Child processes of actseq (simulations, SUMO's tools) that never outlive it. Each child gets a parent-death signal
// (SIGTERM: it dies even when this process is SIGKILLed). From the first child on, a SIGTERM, SIGINT or SIGHUP to this
// process (where that signal still has its default action) is forwarded to the live children, they are waited for,
// and this process then dies of the same signal (a shell shows exit code 128 + N); no thread acts on a child's death
// meanwhile, so the signal, not a "simulation failed" error, decides how the process ends.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace actseq::sim {

// Starts `body` in a forked child (a copy of this process with only the calling thread; libsumo allows one
// simulation per process, so parallel simulations each get one). In the child: stdin is /dev/null, stdout and
// stderr are appended to `log_file`, and the parent-death signal is SIGTERM. The child _exit()s with body's return
// value; an exception escaping `body` exits with its actseq exit code (10 for others) after writing what() as one
// line to `error_file` (and the log), which is how the parent learns why. Stdio is flushed before the fork so that
// nothing buffered is written twice.
// The child runs until it returns: whoever started it must wait_child() it from the same thread (the parent-death
// signal follows the thread that forked).
pid_t fork_child(const std::function<int()>& body, const std::filesystem::path& log_file,
                 const std::filesystem::path& error_file);

// Runs argv[0] (looked up on PATH before the fork) in a child, no shell, with stdout and stderr appended to
// `log_file` and stdin /dev/null; parent-death signal SIGTERM. Throws ExternalError when argv[0] is not found.
pid_t spawn_program(const std::vector<std::string>& argv, const std::filesystem::path& log_file);

// Waits for a child started by fork_child or spawn_program (EINTR retried) and returns its wait status.
int wait_child(pid_t pid);

// "exit status N" / "killed by signal N (Terminated)" for a wait status.
std::string describe_wait_status(int status);

}  // namespace actseq::sim
