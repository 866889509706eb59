// All outputs of one command staged beside their targets and committed together at the end, so that a command
// failing half-way (its second output, a plot) leaves none of its outputs and the previous versions untouched.
#pragma once

#include <filesystem>
#include <vector>

namespace actseq {

class StagedOutputs {
 public:
  StagedOutputs() = default;
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  ~StagedOutputs();  // not committed: every temporary removed

  // Where to write the file that `target` will become (a temporary name beside it: core/atomic_file.hpp).
  std::filesystem::path file(const std::filesystem::path& target);
  // A new empty folder beside `target` to write files into; at commit they move into `target` (created if
  // needed, other files in it stay).
  std::filesystem::path folder(const std::filesystem::path& target);
  // A new empty folder beside `target` that replaces it as a whole at commit (swap_in_folder): nothing of an
  // older `target` survives, and a failure before commit leaves the older one untouched.
  std::filesystem::path replacement_folder(const std::filesystem::path& target);

  // Moves every staged output into place, in the order staged. A FIFO or character device target (/dev/null)
  // receives the bytes directly; a symlink's target is replaced, the link kept. IoError naming the path.
  void commit();

 private:
  struct Staged {
    std::filesystem::path target;
    std::filesystem::path temp;
    enum class Kind { file, merged_folder, replacement_folder } kind = Kind::file;
  };
  std::filesystem::path new_folder_beside(const std::filesystem::path& target, Staged::Kind kind);

  std::vector<Staged> staged_;
  bool committed_ = false;
};

// Replaces folder `target` by the complete folder `staged` (a sibling of it): the old folder is renamed aside,
// the new one renamed in, the old removed; if the second rename fails the old folder is put back.
void swap_in_folder(const std::filesystem::path& staged, const std::filesystem::path& target);

}  // namespace actseq
