#include "actseq/core/file_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <utility>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"

namespace actseq {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kJournalHeader = "actseq file set 1";

bool is_plain_file_name(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos &&
         name.find('\0') == std::string::npos && name.find('\t') == std::string::npos &&
         name.find('\n') == std::string::npos;
}

void rename_into_place(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) throw IoError(fmt::format("cannot rename {} to {}: {}", from.string(), to.string(), ec.message()));
}

void remove_file(const fs::path& path) {
  std::error_code ec;
  fs::remove(path, ec);
  if (ec) throw IoError(fmt::format("cannot remove {}: {}", path.string(), ec.message()));
}

struct Journal {
  std::vector<std::pair<std::string, std::string>> renames;
  std::vector<std::string> removals;
};

std::string format_journal(const Journal& journal) {
  std::string text = std::string(kJournalHeader) + "\n";
  for (const auto& [temporary, target] : journal.renames) text += fmt::format("rename\t{}\t{}\n", temporary, target);
  for (const std::string& name : journal.removals) text += fmt::format("remove\t{}\n", name);
  return text;
}

Journal parse_journal(const std::string& text, const fs::path& path) {
  Journal journal;
  std::istringstream lines(text);
  std::string line;
  long number = 0;
  auto malformed = [&](const std::string& what) { return InputError(path.string(), number, what); };
  while (std::getline(lines, line)) {
    ++number;
    if (number == 1) {
      if (line != kJournalHeader) throw malformed("not an actseq file-set journal");
      continue;
    }
    std::vector<std::string> fields;
    std::istringstream split(line);
    for (std::string field; std::getline(split, field, '\t');) fields.push_back(field);
    for (std::size_t i = 1; i < fields.size(); ++i) {
      if (!is_plain_file_name(fields[i])) throw malformed("names a file outside its folder");
    }
    if (fields.size() == 3 && fields[0] == "rename" && is_temporary_name(fields[1])) {
      journal.renames.emplace_back(fields[1], fields[2]);
    } else if (fields.size() == 2 && fields[0] == "remove") {
      journal.removals.push_back(fields[1]);
    } else {
      throw malformed("expected 'rename TEMPORARY TARGET' or 'remove NAME'");
    }
  }
  if (number == 0 || !text.ends_with('\n')) throw malformed("truncated (no complete journal)");
  return journal;
}

// The removals and renames of a written journal, then the journal itself: idempotent, so a kill anywhere in it is
// finished by running it again. When no temporary is left the set is complete (only the journal was left to delete):
// a file made since (a calibration fitted for the new weights) is not removed again.
void apply_journal(const fs::path& folder, const Journal& journal, const fs::path& journal_path) {
  const auto pending = [&](const std::string& temporary) { return fs::exists(fs::symlink_status(folder / temporary)); };
  const bool any_pending = std::any_of(journal.renames.begin(), journal.renames.end(),
                                       [&](const auto& rename) { return pending(rename.first); });
  if (any_pending) {
    for (const std::string& name : journal.removals) remove_file(folder / name);
    bool first = true;
    for (const auto& [temporary, target] : journal.renames) {
      if (pending(temporary)) rename_into_place(folder / temporary, folder / target);
      if (first) fault_point("file-set:renaming", folder / target);
      first = false;
    }
  }
  remove_file(journal_path);
}

}  // namespace

void fault_point(const std::string& point, const fs::path& path) {
  const char* wanted = std::getenv("ACTSEQ_FAULT_POINT");
  if (wanted == nullptr) return;
  if (point == wanted) std::raise(SIGKILL);
  if (point + ":enospc" == wanted) {
    throw IoError(fmt::format("cannot write {}: {}", path.string(), std::strerror(ENOSPC)));
  }
}

FileSetCommit::FileSetCommit(fs::path folder, std::string journal_name)
    : folder_(std::move(folder)), journal_name_(std::move(journal_name)) {}

FileSetCommit::~FileSetCommit() {
  if (committed_) return;
  for (const auto& [temporary, target] : renames_) {
    std::error_code ec;
    fs::remove(folder_ / temporary, ec);
  }
}

fs::path FileSetCommit::stage(const std::string& name) {
  if (!is_plain_file_name(name)) throw InternalError("file set: '" + name + "' is not a file name");
  fs::path temporary = temporary_name_for(folder_ / name);
  renames_.emplace_back(temporary.filename().string(), name);
  return temporary;
}

void FileSetCommit::remove(const std::string& name) {
  if (!is_plain_file_name(name)) throw InternalError("file set: '" + name + "' is not a file name");
  removals_.push_back(name);
}

void FileSetCommit::commit() {
  if (committed_) throw InternalError("file set committed twice");
  const fs::path journal_path = folder_ / journal_name_;
  for (const auto& [temporary, target] : renames_) {
    if (!fs::is_regular_file(folder_ / temporary)) {
      throw InternalError(fmt::format("file set: {} was staged but not written", (folder_ / target).string()));
    }
  }
  fault_point("file-set:staged", journal_path);
  const Journal journal{renames_, removals_};
  write_file_atomically(journal_path, format_journal(journal));
  committed_ = true;  // from here on the journal finishes the set: the temporaries are the new files
  apply_journal(folder_, journal, journal_path);
}

bool complete_file_set(const fs::path& folder, const std::string& journal_name) {
  const fs::path journal_path = folder / journal_name;
  if (!fs::exists(fs::symlink_status(journal_path))) return false;
  apply_journal(folder, parse_journal(read_file(journal_path), journal_path), journal_path);
  return true;
}

}  // namespace actseq
