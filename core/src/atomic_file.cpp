#include "actseq/core/atomic_file.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "actseq/core/error.hpp"

namespace actseq {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxSymlinkHops = 40;  // as the kernel's ELOOP limit

// Paths as the rest of actseq prints them; main escapes control bytes in the final line.
std::string shown(const fs::path& path) { return path.string(); }

std::string reason(int error_number) {
  return error_number == 0 ? std::string("unknown reason") : std::string(std::strerror(error_number));
}

// The start time of process `pid` in clock ticks since boot (/proc/<pid>/stat field 22); nullopt when there is no
// such process (or no /proc). A pid and its start time name one process for the life of the machine.
std::optional<std::uint64_t> process_start_time(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  if (!in) return std::nullopt;
  const std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t comm_end = stat.rfind(')');  // the command name may hold spaces and parentheses
  if (comm_end == std::string::npos) return std::nullopt;
  std::istringstream fields(stat.substr(comm_end + 1));
  std::string field;
  for (int i = 3; i <= 22 && fields >> field; ++i)
    if (i == 22) {
      std::uint64_t ticks = 0;
      const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), ticks);
      if (ec == std::errc() && end == field.data() + field.size()) return ticks;
    }
  return std::nullopt;
}

// This process's start time, 0 when /proc cannot tell (then a writer is only known gone when its pid is). Cached per
// pid: a child forked without exec has its own start time, and naming its temporaries with the parent's would let
// a cleaner take the live child for a reused pid.
std::uint64_t own_start_time() {
  static std::atomic<pid_t> cached_pid{0};
  static std::atomic<std::uint64_t> cached_ticks{0};
  const pid_t pid = ::getpid();
  if (cached_pid.load() != pid) {
    cached_ticks.store(process_start_time(pid).value_or(0));
    cached_pid.store(pid);
  }
  return cached_ticks.load();
}

// FNV-1a over the name's other parts: not a secret, but no name a person picks by hand carries the right tag.
std::string temporary_tag(std::string_view base, std::string_view owner_and_counter) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const std::string_view part : {std::string_view("actseq temporary"), base, owner_and_counter})
    for (const char c : part) {
      hash ^= static_cast<unsigned char>(c);
      hash *= 0x100000001b3ULL;
    }
  return fmt::format("{:016x}", hash);
}

struct TemporaryOwner {
  pid_t pid = 0;
  std::uint64_t start_time = 0;
};

bool all_digits(std::string_view s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string_view::npos;
}

// The writer of a "<name>.tmp.<pid>.<start>.<n>.<tag>" name whose tag checks; nullopt for any other name.
std::optional<TemporaryOwner> temporary_owner(const std::string& name) {
  const std::size_t at = name.rfind(".tmp.");
  if (at == std::string::npos || at == 0) return std::nullopt;
  std::vector<std::string_view> parts;
  std::string_view rest = std::string_view(name).substr(at + 5);
  for (std::size_t dot; (dot = rest.find('.')) != std::string_view::npos; rest.remove_prefix(dot + 1))
    parts.push_back(rest.substr(0, dot));
  parts.push_back(rest);
  if (parts.size() != 4 || !all_digits(parts[0]) || !all_digits(parts[1]) || !all_digits(parts[2])) return std::nullopt;
  const std::string_view owner_and_counter = std::string_view(name).substr(at + 5, name.size() - at - 5 - 17);
  if (parts[3] != temporary_tag(std::string_view(name).substr(0, at), owner_and_counter)) return std::nullopt;
  TemporaryOwner owner;
  long pid = 0;
  if (std::from_chars(parts[0].data(), parts[0].data() + parts[0].size(), pid).ec != std::errc() || pid <= 0 ||
      std::from_chars(parts[1].data(), parts[1].data() + parts[1].size(), owner.start_time).ec != std::errc())
    return std::nullopt;
  owner.pid = static_cast<pid_t>(pid);
  return owner;
}

// Gone: no process has the pid, or the one that has it started at another time (the pid was reused).
bool writer_is_gone(const TemporaryOwner& owner) {
  if (owner.pid == ::getpid()) return false;
  if (::kill(owner.pid, 0) == -1 && errno == ESRCH) return true;
  if (owner.start_time == 0) return false;  // the writer could not read its start time: its pid alone decides
  const std::optional<std::uint64_t> start = process_start_time(owner.pid);
  return start && *start != owner.start_time;
}

// Stale temporaries are looked for once per folder and process: a folder of many shards is listed once.
void clean_folder_once(const fs::path& dir) {
  static std::mutex mutex;
  static std::set<fs::path> cleaned;
  {
    const std::lock_guard lock(mutex);
    if (!cleaned.insert(dir.empty() ? fs::path(".") : dir).second) return;
  }
  remove_stale_temporaries(dir.empty() ? fs::path(".") : dir);
}

// The nearest folder of `path` that exists (the path itself when it is one), for statvfs.
fs::path nearest_existing_folder(const fs::path& path) {
  std::error_code ec;
  fs::path folder = path.empty() ? fs::path(".") : path;
  while (!fs::is_directory(folder, ec)) {
    if (!folder.has_parent_path() || folder.parent_path() == folder) return ".";
    folder = folder.parent_path();
  }
  return folder;
}

std::string fmt_cannot_write(const fs::path& path, const std::string& why) {
  return "cannot write " + shown(path) + ": " + why;
}

}  // namespace

std::string file_system_full_or_read_only(const fs::path& path) {
  const fs::path folder = nearest_existing_folder(path);
  struct statvfs stats {};
  if (::statvfs(folder.c_str(), &stats) != 0) return {};
  if (stats.f_flag & ST_RDONLY)
    return fmt::format("{} ({} is on a read-only mount)", std::strerror(EROFS), folder.string());
  // A write cut short by a full disk leaves less than a block or two: 64 KiB is "full" for every file system here.
  const std::uintmax_t free_bytes = std::uintmax_t{stats.f_bavail} * stats.f_frsize;
  if (free_bytes < (std::uintmax_t{64} << 10) || stats.f_favail == 0)
    return fmt::format("{} ({} bytes free on {})", std::strerror(ENOSPC), free_bytes, folder.string());
  return {};
}

std::string write_failure_reason(const fs::path& path, int error_number) {
  // Reasons about the file system itself are believed; any other errno may be a leftover of an unrelated call.
  if (error_number == ENOSPC || error_number == EROFS || error_number == EACCES || error_number == EDQUOT ||
      error_number == EFBIG || error_number == EIO || error_number == EPERM)
    return std::strerror(error_number);
  if (std::string found = file_system_full_or_read_only(path); !found.empty()) return found;
  return reason(error_number);
}

fs::path resolve_output_path(const fs::path& path) {
  fs::path current = path;
  for (int hop = 0; hop < kMaxSymlinkHops; ++hop) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(current, ec))) return current;
    const fs::path target = fs::read_symlink(current, ec);
    if (ec) throw IoError(fmt_cannot_write(path, ec.message()));
    current = target.is_absolute() ? target : current.parent_path() / target;
  }
  throw IoError("cannot write " + shown(path) + ": too many levels of symbolic links");
}

OutputKind output_kind(const fs::path& path) {
  // The kernel follows every link itself, /proc/self/fd magic links (/dev/stdout on a pipe) included.
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  switch (status.type()) {
    case fs::file_type::not_found:  // a new file, or a dangling link whose target will be created
    case fs::file_type::regular:
      return OutputKind::regular_file;
    case fs::file_type::fifo:
    case fs::file_type::character:
      return OutputKind::stream_device;
    case fs::file_type::directory:
      throw IoError(fmt_cannot_write(path, "it is a folder, not a file"));
    default:
      if (ec) throw IoError(fmt_cannot_write(path, ec.message()));
      throw IoError(fmt_cannot_write(path, "it is a special file (not regular, a FIFO or a character device)"));
  }
}

void remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::optional<TemporaryOwner> owner = temporary_owner(it->path().filename().string());
    if (!owner || !writer_is_gone(*owner)) continue;
    std::error_code remove_ec;
    const fs::file_status status = it->symlink_status(remove_ec);
    if (fs::is_regular_file(status))
      fs::remove(it->path(), remove_ec);
    else if (fs::is_directory(status))
      fs::remove_all(it->path(), remove_ec);
  }
}

bool is_temporary_name(const std::string& file_name) { return temporary_owner(file_name).has_value(); }

fs::path detail::temporary_name_for_writer(const fs::path& path, long pid, std::uint64_t start_time, unsigned counter) {
  fs::path base = path;
  if (!base.has_filename()) base = base.parent_path();  // "dir/" names the folder
  std::string base_name = base.filename().string();
  const std::string owner_and_counter = fmt::format("{}.{}.{}", pid, start_time, counter);
  // A temporary beside a name of up to NAME_MAX bytes must fit too: its copy of the name is cut to make room for the
  // suffix (the tag is hashed from the name as cut, so the clean-up still recognises it).
  constexpr std::size_t kNameMax = 255;
  const std::size_t suffix_bytes = std::string_view(".tmp.").size() + owner_and_counter.size() + 1 + 16;
  if (base_name.size() + suffix_bytes > kNameMax)
    base_name.resize(kNameMax > suffix_bytes ? kNameMax - suffix_bytes : 1);
  return base.parent_path() /
         fmt::format("{}.tmp.{}.{}", base_name, owner_and_counter, temporary_tag(base_name, owner_and_counter));
}

fs::path temporary_name_for(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  return detail::temporary_name_for_writer(path, ::getpid(), own_start_time(),
                                           counter.fetch_add(1, std::memory_order_relaxed));
}

AtomicFileWriter::AtomicFileWriter(fs::path path, bool binary) : path_(std::move(path)) {
  const OutputKind kind = output_kind(path_);
  const std::ios::openmode mode =
      binary ? std::ios::out | std::ios::binary | std::ios::trunc : std::ios::out | std::ios::trunc;
  if (kind == OutputKind::stream_device) {
    target_ = path_;  // opened through its links by the kernel
    errno = 0;
    out_.open(path_, mode);
    if (!out_) throw IoError(fmt_cannot_write(path_, reason(errno)));
    return;
  }
  target_ = resolve_output_path(path_);
  if (target_.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(target_.parent_path(), ec);
    if (ec) throw IoError(fmt_cannot_write(path_, "cannot create its folder: " + ec.message()));
  }
  clean_folder_once(target_.parent_path());
  temp_path_ = temporary_name_for(target_);
  errno = 0;
  out_.open(temp_path_, mode);
  if (!out_) throw IoError(fmt_cannot_write(path_, write_failure_reason(target_, errno)));
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_ && !temp_path_.empty()) {
    out_.close();
    std::error_code ec;
    fs::remove(temp_path_, ec);
  }
}

void AtomicFileWriter::commit() {
  errno = 0;
  out_.flush();
  if (!out_) throw IoError("write failed for " + shown(path_) + ": " + write_failure_reason(target_, errno));
  errno = 0;
  out_.close();
  if (out_.fail()) throw IoError("write failed for " + shown(path_) + ": " + write_failure_reason(target_, errno));
  if (!temp_path_.empty()) {
    // The target may have changed since the writer opened: never rename over a folder or a device.
    if (output_kind(target_) != OutputKind::regular_file)
      throw IoError(fmt_cannot_write(path_, "it became a FIFO or device while being written"));
    std::error_code ec;
    fs::rename(temp_path_, target_, ec);
    if (ec) throw IoError("cannot rename " + shown(temp_path_) + " to " + shown(path_) + ": " + ec.message());
  }
  committed_ = true;
}

void write_file_atomically(const fs::path& path, std::string_view contents) {
  AtomicFileWriter writer(path, true);
  writer.stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
  writer.commit();
}

std::string read_file(const fs::path& path, std::uintmax_t max_bytes) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open " + shown(path));  // the message tests and users know
  const auto in_units = [](std::uintmax_t bytes) {
    const auto value = static_cast<double>(bytes);
    if (bytes >= (std::uintmax_t{1} << 30)) return fmt::format("{:.1f} GiB", value / (1 << 30));
    if (bytes >= (std::uintmax_t{1} << 20)) return fmt::format("{:.1f} MiB", value / (1 << 20));
    return fmt::format("{} bytes", bytes);
  };
  const std::string limit = fmt::format("over the {} limit for an input file", in_units(max_bytes));
  // A regular file is read in one piece of its size (one byte more shows whether it grew); pipes and devices have
  // no size and are read in growing steps, never more than one byte past the limit.
  std::error_code ec;
  const std::uintmax_t size = fs::is_regular_file(path, ec) ? fs::file_size(path, ec) : 0;
  if (!ec && size > max_bytes)
    throw IoError(fmt::format("{} is {}{}, {}", shown(path), in_units(size),
                              size >= (std::uintmax_t{1} << 20) ? fmt::format(" ({} bytes)", size) : "", limit));
  const std::uintmax_t most_read = max_bytes == std::numeric_limits<std::uintmax_t>::max() ? max_bytes : max_bytes + 1;
  std::string text(ec ? 0 : static_cast<std::size_t>(size) + 1, '\0');
  std::size_t used = 0;
  while (in) {
    if (used == text.size())
      text.resize(
          static_cast<std::size_t>(std::min<std::uintmax_t>(std::max<std::size_t>(2 * used, 1 << 16), most_read)));
    in.read(text.data() + used, static_cast<std::streamsize>(text.size() - used));
    used += static_cast<std::size_t>(in.gcount());
    if (used > max_bytes)
      throw IoError(fmt::format("{} gave more than {} without ending, {}", shown(path), in_units(max_bytes), limit));
  }
  if (in.bad()) throw IoError("read failed for " + shown(path) + ": " + reason(errno));
  text.resize(used);
  return text;
}

}  // namespace actseq
