// The files and folders one command reads and writes, checked before it writes anything: an output never
// replaces an input, another output, or anything inside an input folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace actseq {

// How a command uses an output folder.
enum class FolderWrite {
  files_into,  // writes named files into it; other files in it stay
  replaced,    // the folder as a whole is replaced (staged beside it and swapped in): nothing in it may be an input
};

// Declare every path with the option that gave it (for the message), then check(). Empty paths (an output that
// was not asked for) are ignored. Comparison follows symlinks and "..", and hard links of existing files.
class IoPaths {
 public:
  IoPaths& input_file(std::string option, std::filesystem::path path);
  IoPaths& input_folder(std::string option, std::filesystem::path path);  // nothing inside it may be written
  IoPaths& output_file(std::string option, std::filesystem::path path);
  IoPaths& output_folder(std::string option, std::filesystem::path path, FolderWrite use);

  // ConfigError naming both paths and options for the first collision: an output that is an input or another
  // output, an output inside an input folder, an input inside a replaced output folder; ConfigError for an
  // existing output of the wrong kind (a folder given as an output file, a file given as an output folder).
  void check() const;

 private:
  struct Entry {
    std::string option;
    std::filesystem::path path;
    bool folder = false;
    FolderWrite use = FolderWrite::files_into;
  };
  std::vector<Entry> inputs_;
  std::vector<Entry> outputs_;
};

// True when `a` and `b` name the same file or folder (existing: same inode; otherwise the same resolved path).
bool same_path(const std::filesystem::path& a, const std::filesystem::path& b);
// True when `path` is `folder` or lies anywhere below it (symlinks and ".." resolved).
bool is_within(const std::filesystem::path& path, const std::filesystem::path& folder);

}  // namespace actseq
