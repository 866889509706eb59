// Child processes die with their parent: a SIGTERM to the parent alone takes its children down, a killed parent's
// children get their parent-death signal, and a child's error line reaches the parent. No SUMO involved: the
// children sleep; the "parent" is a process the test forks, so that the test itself survives the signals.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/sim/child_process.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::sim {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

// A process is gone once it no longer exists or is a zombie nobody reaped yet (it runs no more).
bool process_gone(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return true;
  std::string line;
  std::getline(stat, line);
  const std::size_t close = line.rfind(')');
  return close == std::string::npos || line.substr(close + 2, 1) == "Z";
}

bool gone_within(pid_t pid, std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!process_gone(pid)) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// Forks a "parent" that starts a sleeping fork_child and a `sleep 1000` program, writes their pids to `pid_file`
// and waits for them; returns the parent's pid once the pids are written.
pid_t start_parent_with_children(const fs::path& dir, std::vector<pid_t>& children) {
  const fs::path pid_file = dir / "children.txt";
  const pid_t parent = ::fork();
  if (parent == 0) {
    ::signal(SIGTERM, SIG_DFL);  // as in a foreground command, whatever the test runner ignores
    ::signal(SIGINT, SIG_DFL);
    try {
      const pid_t simulation = fork_child(
          [] {
            while (true) ::pause();
            return 0;
          },
          dir / "child.log", dir / "child.error");
      const pid_t tool = spawn_program({"sleep", "1000"}, dir / "tool.log");
      write_file_atomically(pid_file, std::to_string(simulation) + " " + std::to_string(tool) + "\n");
      wait_child(simulation);
      wait_child(tool);
    } catch (...) {
    }
    ::_exit(0);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!fs::exists(pid_file) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::ifstream in(pid_file);
  pid_t a = 0, b = 0;
  in >> a >> b;
  children = {a, b};
  return parent;
}

TEST(ChildProcess, SigtermToTheParentAloneEndsItsChildrenAndThenTheParentWithTheSignal) {
  for (const int signo : {SIGTERM, SIGINT}) {
    SCOPED_TRACE(strsignal(signo));
    const ScratchDir dir("children_sigterm");
    std::vector<pid_t> children;
    const pid_t parent = start_parent_with_children(dir, children);
    ASSERT_GT(children[0], 0);
    ASSERT_GT(children[1], 0);
    EXPECT_FALSE(process_gone(children[0]));
    EXPECT_FALSE(process_gone(children[1]));
    ::kill(parent, signo);  // the parent only, as a supervisor or `timeout` does
    int status = 0;
    ASSERT_EQ(::waitpid(parent, &status, 0), parent);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), signo);  // a shell shows 128 + signo
    // The parent waited for its children before it died: they are gone already, not merely dying.
    EXPECT_TRUE(process_gone(children[0])) << "simulation child " << children[0] << " outlived its parent";
    EXPECT_TRUE(process_gone(children[1])) << "tool child " << children[1] << " outlived its parent";
  }
}

TEST(ChildProcess, ChildrenOfAKilledParentGetTheirParentDeathSignal) {
  const ScratchDir dir("children_sigkill");
  std::vector<pid_t> children;
  const pid_t parent = start_parent_with_children(dir, children);
  ASSERT_GT(children[0], 0);
  ::kill(parent, SIGKILL);  // no handler can run: only the kernel's parent-death signal is left
  ::waitpid(parent, nullptr, 0);
  EXPECT_TRUE(gone_within(children[0], std::chrono::seconds(5))) << children[0];
  EXPECT_TRUE(gone_within(children[1], std::chrono::seconds(5))) << children[1];
}

TEST(ChildProcess, TheChildsErrorLineAndExitCodeReachTheParent) {
  const ScratchDir dir("child_error");
  const pid_t pid = fork_child([]() -> int { throw InputError("routes.xml", 12, "unknown edge\nE7"); },
                               dir / "child.log", dir / "child.error");
  const int status = wait_child(pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);                                                // InputError's exit code
  EXPECT_EQ(read_file(dir / "child.error"), "routes.xml:12: unknown edge\\nE7\n");  // one line
  EXPECT_NE(read_file(dir / "child.log").find("actseq: error: routes.xml:12"), std::string::npos);
  EXPECT_EQ(describe_wait_status(status), "exit status 3");
}

TEST(ChildProcess, AChildReturnsItsStatusAndBufferedOutputIsNotWrittenTwice) {
  const ScratchDir dir("child_ok");
  std::FILE* out = std::fopen((dir / "parent.txt").c_str(), "w");
  ASSERT_NE(out, nullptr);
  std::fputs("written once\n", out);  // still buffered when the child is forked
  const pid_t pid = fork_child([] { return 5; }, dir / "child.log", dir / "child.error");
  EXPECT_EQ(WEXITSTATUS(wait_child(pid)), 5);
  std::fclose(out);
  EXPECT_EQ(read_file(dir / "parent.txt"), "written once\n");
  EXPECT_FALSE(fs::exists(dir / "child.error"));
}

TEST(ChildProcess, AProgramNotOnThePathIsAnExternalErrorNamingIt) {
  const ScratchDir dir("no_program");
  try {
    spawn_program({"actseq-no-such-program"}, dir / "log");
    FAIL() << "started a program that does not exist";
  } catch (const ExternalError& e) {
    EXPECT_NE(std::string(e.what()).find("actseq-no-such-program"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace actseq::sim
