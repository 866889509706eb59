#include "actseq/core/staged_outputs.hpp"

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"

namespace actseq {

namespace fs = std::filesystem;

namespace {

void create_parent(const fs::path& path) {
  if (!path.has_parent_path()) return;
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec) throw IoError("cannot write " + path.string() + ": cannot create its folder: " + ec.message());
}

void move_into_place(const fs::path& temp, const fs::path& target) {
  if (output_kind(target) == OutputKind::stream_device) {
    write_file_atomically(target, read_file(temp));  // written directly, the device stays
    std::error_code ec;
    fs::remove(temp, ec);
    return;
  }
  std::error_code ec;
  fs::rename(temp, resolve_output_path(target), ec);
  if (ec) throw IoError("cannot rename " + temp.string() + " to " + target.string() + ": " + ec.message());
}

}  // namespace

StagedOutputs::~StagedOutputs() {
  if (committed_) return;
  for (const Staged& s : staged_) {
    std::error_code ec;
    fs::remove_all(s.temp, ec);
  }
}

fs::path StagedOutputs::file(const fs::path& target) {
  // A folder or block device is refused now, before any work; a device's bytes wait in the temp folder.
  if (output_kind(target) == OutputKind::stream_device) {
    staged_.push_back(
        {target, temporary_name_for(fs::temp_directory_path() / "actseq-device-output"), Staged::Kind::file});
    return staged_.back().temp;
  }
  const fs::path resolved = resolve_output_path(target);
  create_parent(resolved);
  remove_stale_temporaries(resolved.has_parent_path() ? resolved.parent_path() : fs::path("."));
  staged_.push_back({target, temporary_name_for(resolved), Staged::Kind::file});
  return staged_.back().temp;
}

fs::path StagedOutputs::folder(const fs::path& target) {
  return new_folder_beside(target, Staged::Kind::merged_folder);
}

fs::path StagedOutputs::replacement_folder(const fs::path& target) {
  return new_folder_beside(target, Staged::Kind::replacement_folder);
}

fs::path StagedOutputs::new_folder_beside(const fs::path& target, Staged::Kind kind) {
  std::error_code ec;
  if (fs::exists(target, ec) && !fs::is_directory(target, ec))
    throw IoError("cannot write into " + target.string() + ": it exists and is not a folder");
  fs::path base = target;
  if (!base.has_filename()) base = base.parent_path();
  create_parent(base);
  remove_stale_temporaries(base.has_parent_path() ? base.parent_path() : fs::path("."));
  fs::path temp = temporary_name_for(base);
  fs::create_directory(temp, ec);
  if (ec) throw IoError("cannot create folder " + temp.string() + ": " + ec.message());
  staged_.push_back({base, temp, kind});
  return temp;
}

void StagedOutputs::commit() {
  for (const Staged& s : staged_) {
    if (s.kind == Staged::Kind::file) {
      move_into_place(s.temp, s.target);
      continue;
    }
    if (s.kind == Staged::Kind::replacement_folder) {
      swap_in_folder(s.temp, s.target);
      continue;
    }
    std::error_code ec;
    if (!fs::exists(s.target, ec)) {
      fs::rename(s.temp, s.target, ec);
      if (!ec) continue;
    }
    fs::create_directories(s.target, ec);
    for (const fs::directory_entry& entry : fs::directory_iterator(s.temp))
      move_into_place(entry.path(), s.target / entry.path().filename());
    fs::remove_all(s.temp, ec);
  }
  committed_ = true;
}

void swap_in_folder(const fs::path& staged, const fs::path& target) {
  std::error_code ec;
  fs::path old;
  if (fs::exists(fs::symlink_status(target, ec))) {
    old = temporary_name_for(target);
    fs::rename(target, old, ec);
    if (ec) throw IoError("cannot move the old " + target.string() + " aside: " + ec.message());
  }
  fs::rename(staged, target, ec);
  if (ec) {
    std::error_code restore_ec;
    if (!old.empty()) fs::rename(old, target, restore_ec);
    throw IoError("cannot move " + staged.string() + " to " + target.string() + ": " + ec.message());
  }
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace actseq
