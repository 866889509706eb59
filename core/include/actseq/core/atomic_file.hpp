// Atomic file writes (temp file + rename): a killed run never leaves a half-written file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace actseq {

// How an output path is written: a regular (or new) file atomically, a FIFO or character device (/dev/null, a
// pipe) directly, since replacing it by rename would destroy it. Anything else (a folder, a block device, a socket)
// is refused with IoError.
enum class OutputKind { regular_file, stream_device };

// The file an output path names once symlinks are followed (a dangling link: the file it points to), so that a
// write replaces the link's target and keeps the link.
std::filesystem::path resolve_output_path(const std::filesystem::path& path);
// OutputKind of what `path` names (links followed); IoError naming the path for a folder or another special file.
OutputKind output_kind(const std::filesystem::path& path);

// Temporaries are named "<name>.tmp.<pid>.<start>.<n>.<tag>": the writing process, its start time (so a reused pid
// is not taken for the writer), a counter, and a 16-hex tag hashed from the rest. The tag is the proof that actseq
// made the name: a user's file that merely looks like a temporary ("x.tmp.123.4") never matches, so the clean-up
// cannot delete it.
//
// Removes the temporaries in `dir` (files and folders) whose writing process is gone (a killed run); those of live
// processes stay, and so does every name that is not provably an actseq temporary. Called once per folder and
// process by AtomicFileWriter; never throws.
void remove_stale_temporaries(const std::filesystem::path& dir);

// Whether `file_name` (no folder) is a temporary this program names (live writer or not).
bool is_temporary_name(const std::string& file_name);

// A unique temporary name beside `path` (the name remove_stale_temporaries recognises).
std::filesystem::path temporary_name_for(const std::filesystem::path& path);

namespace detail {
// The temporary name that writer (pid, start time in ticks since boot) gives its n-th file beside `path`: tests make
// names of other (gone or reused) writers with it.
std::filesystem::path temporary_name_for_writer(const std::filesystem::path& path, long pid, std::uint64_t start_time,
                                                unsigned counter);
}  // namespace detail

// Stream to a temporary beside the target (temporary_name_for); commit() flushes and renames over the target (`path`
// with symlinks followed). A FIFO or character device is written directly. Destroyed without commit: temp removed.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path, bool binary = false);
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter();

  std::ofstream& stream() { return out_; }
  void commit();

 private:
  std::filesystem::path path_;       // as given, for messages
  std::filesystem::path target_;     // symlinks followed
  std::filesystem::path temp_path_;  // empty when writing a stream device directly
  std::ofstream out_;
  bool committed_ = false;
};

// Largest file read_file takes unless told otherwise: 2 GiB. Every reader holds its input whole in memory and builds
// a few times its size in parsed structures (a 36 MB SUMO network of 91k lanes peaks near 200 MB), so a bigger
// input is a wrong path or an endless device rather than a map or a recording. A caller that knows better passes
// its own max_bytes.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{2} << 30;

// Why a write to `path` failed, for a message: strerror(error_number) when it names a reason, else what the file
// system of the nearest existing folder says (a stream's failed write often leaves errno 0 or overwritten by the time
// the stream is checked): "No space left on device (N bytes free on FOLDER)" when (nearly) full, "Read-only file
// system" when mounted so, else "unknown reason". Issue 24 class 6: a full disk lost its reason outside training.
std::string write_failure_reason(const std::filesystem::path& path, int error_number);
// "No space left on device (...)" / "Read-only file system (...)" when the file system holding `path` (or its nearest
// existing folder) is full or read-only, else empty: for a child process (SUMO's tools) whose output is cut short.
std::string file_system_full_or_read_only(const std::filesystem::path& path);

// Whole-file helpers built on AtomicFileWriter / ifstream; throw IoError naming the path (and the reason).
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);
// A file over max_bytes (a regular file by its size, a pipe or device once that much is read) is an IoError that
// names the file, its size and the limit.
std::string read_file(const std::filesystem::path& path, std::uintmax_t max_bytes = kMaxInputFileBytes);

}  // namespace actseq
