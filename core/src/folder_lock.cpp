#include "actseq/core/folder_lock.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"

namespace actseq {

namespace fs = std::filesystem;

namespace {

std::string owner_of(const fs::path& file) {
  std::ifstream in(file);
  std::string pid;
  std::getline(in, pid);
  return pid.empty() ? "(unknown)" : pid;
}

// The lock file may be removed by its previous owner between our open and our flock: then we locked a file that
// no longer has the name, and must try again on the new one.
bool still_named(int fd, const fs::path& file) {
  struct stat by_fd {};
  struct stat by_name {};
  return ::fstat(fd, &by_fd) == 0 && ::stat(file.c_str(), &by_name) == 0 && by_fd.st_ino == by_name.st_ino &&
         by_fd.st_dev == by_name.st_dev;
}

}  // namespace

FolderLock::FolderLock(const fs::path& folder, const std::string& activity)
    : folder_(folder), file_(folder / file_name) {
  std::error_code ec;
  created_folder_ = fs::create_directories(folder_, ec);
  if (ec) throw IoError(fmt::format("cannot create {}: {}", quote_for_message(folder_.string()), ec.message()));
  while (true) {
    fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw IoError(
          fmt::format("cannot create the lock file {}: {}", quote_for_message(file_.string()), std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      ::close(fd_);
      fd_ = -1;
      if (error == EWOULDBLOCK)
        throw ConfigError(
            fmt::format("{} is being {} by pid {}", quote_for_message(folder_.string()), activity, owner_of(file_)));
      throw IoError(fmt::format("cannot lock {}: {}", quote_for_message(file_.string()), std::strerror(error)));
    }
    if (still_named(fd_, file_)) break;
    ::close(fd_);
  }
  // The pid is only for the message a second builder gets: a failed write does not weaken the lock.
  const std::string pid = fmt::format("{}\n", ::getpid());
  [[maybe_unused]] const bool written =
      ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  ::unlink(file_.c_str());  // while still locked: a waiting process then sees a stale name and retries
  ::close(fd_);
  if (created_folder_) {
    std::error_code ec;
    if (fs::is_empty(folder_, ec) && !ec) fs::remove(folder_, ec);
  }
}

}  // namespace actseq
