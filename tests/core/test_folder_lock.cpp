#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/folder_lock.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq {
namespace {

namespace fs = std::filesystem;

TEST(FolderLock, ASecondBuilderIsToldWhoHoldsTheFolder) {
  const test::ScratchDir scratch("lock");
  const fs::path out = scratch / "out";
  const FolderLock first(out);
  EXPECT_EQ(read_file(out / FolderLock::file_name), std::to_string(::getpid()) + "\n");
  try {
    const FolderLock second(out);
    FAIL() << "two locks on one folder";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "'" + out.string() + "' is being built by pid " + std::to_string(::getpid()));
  }
}

TEST(FolderLock, AnotherProcessIsRefusedUntilTheHolderLetsGo) {
  const test::ScratchDir scratch("lock_process");
  const fs::path out = scratch / "out";
  const auto try_in_child = [&] {
    const pid_t pid = ::fork();
    if (pid == 0) {
      try {
        const FolderLock lock(out, "simulated into");
        ::_exit(0);
      } catch (const ConfigError&) {
        ::_exit(2);
      }
      ::_exit(3);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  {
    const FolderLock lock(out);
    EXPECT_EQ(try_in_child(), 2);
  }
  EXPECT_EQ(try_in_child(), 0);
}

TEST(FolderLock, ReleaseRemovesTheLockAndAFolderItCreatedIfEmpty) {
  const test::ScratchDir scratch("lock_release");
  { const FolderLock lock(scratch / "fresh"); }
  EXPECT_FALSE(fs::exists(scratch / "fresh"));  // a failed command leaves no empty output folder behind
  {
    const FolderLock lock(scratch / "used");
    write_file_atomically(scratch / "used" / "result.txt", "done");
  }
  EXPECT_TRUE(fs::exists(scratch / "used" / "result.txt"));
  EXPECT_FALSE(fs::exists(scratch / "used" / FolderLock::file_name));
  fs::create_directories(scratch / "existing");
  { const FolderLock lock(scratch / "existing"); }
  EXPECT_TRUE(fs::exists(scratch / "existing"));  // not created by the lock: kept even when empty
}

TEST(FolderLock, AStaleLockFileOfADeadBuilderDoesNotBlock) {
  const test::ScratchDir scratch("lock_stale");
  fs::create_directories(scratch / "out");
  write_file_atomically(scratch / "out" / FolderLock::file_name, "999999\n");  // a builder killed with SIGKILL
  EXPECT_NO_THROW(FolderLock(scratch / "out"));
}

}  // namespace
}  // namespace actseq
