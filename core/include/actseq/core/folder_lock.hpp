// An exclusive lock on an output folder, so that two commands never build into one folder at once.
#pragma once

#include <filesystem>
#include <string>

namespace actseq {

// Holds flock(LOCK_EX) on `<folder>/.lock` while alive (the folder is created if needed). The lock file holds the
// owner's pid; the kernel drops the lock when the owner dies, however it dies, so a killed build never blocks the
// next one. Released: the lock file is removed, and a folder the lock created is removed again if still empty.
class FolderLock {
 public:
  // Throws ConfigError "<folder> is being <activity> by pid N" when another process holds it; IoError if the lock
  // file cannot be created.
  explicit FolderLock(const std::filesystem::path& folder, const std::string& activity = "built");
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();

  static constexpr const char* file_name = ".lock";

 private:
  std::filesystem::path folder_;
  std::filesystem::path file_;
  int fd_ = -1;
  bool created_folder_ = false;
};

}  // namespace actseq
