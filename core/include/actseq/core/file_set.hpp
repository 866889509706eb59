// Several files of one folder replaced as one set (a training epoch's checkpoint.pt, weights.pt, log, curves and
// model.json), so that a kill or a full disk at any point leaves either the whole old set or the whole new one.
//
// Each file is written to a temporary name beside its target (atomic_file.hpp's names); then a journal in the folder
// lists the temporaries, their targets and the files the set removes; then the temporaries are renamed over their
// targets (the listed files removed first) and the journal deleted. A failure before the journal leaves the old set and
// temporaries that the next writer's clean-up removes; after the journal, complete_file_set() (run by the next
// writer, under the folder's lock) finishes the renames. A rename within a folder needs no space.
//
// Fault injection for tests: ACTSEQ_FAULT_POINT=file-set:staged (everything staged, no journal yet) or
// file-set:renaming (journal written, one file renamed) kills the process there with SIGKILL; with ":enospc"
// appended the commit fails there with the IoError a full disk gives instead.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace actseq {

class FileSetCommit {
 public:
  // `journal_name`: the journal's file name in `folder` (one per kind of set, e.g. ".epoch-commit").
  FileSetCommit(std::filesystem::path folder, std::string journal_name);
  FileSetCommit(const FileSetCommit&) = delete;
  FileSetCommit& operator=(const FileSetCommit&) = delete;
  ~FileSetCommit();  // not committed: the staged temporaries are removed, the old set stays

  // Where to write the new `name` (a file name in the folder): a temporary path, renamed over it at commit.
  std::filesystem::path stage(const std::string& name);
  // `name` is removed at commit (it belongs to the old set only); a missing file is fine.
  void remove(const std::string& name);

  // Journal, renames, removals, journal deleted. IoError naming the path (with the reason) when a step fails; after
  // the journal is written, a failed commit is finished by complete_file_set().
  void commit();

 private:
  std::filesystem::path folder_;
  std::string journal_name_;
  std::vector<std::pair<std::string, std::string>> renames_;  // temporary, target (file names)
  std::vector<std::string> removals_;
  bool committed_ = false;
};

// Finishes the set whose journal `journal_name` is in `folder` (a commit killed after its journal): renames the
// temporaries still there, removes the listed files, deletes the journal. False when there is no journal. InputError
// naming the journal when it is malformed or names a file outside the folder; IoError when a rename fails.
bool complete_file_set(const std::filesystem::path& folder, const std::string& journal_name);

// The test hook above: SIGKILL at `point` when ACTSEQ_FAULT_POINT names it, an ENOSPC IoError naming `path` when it
// names "<point>:enospc", nothing otherwise.
void fault_point(const std::string& point, const std::filesystem::path& path);

}  // namespace actseq
