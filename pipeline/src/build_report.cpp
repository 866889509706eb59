#include "actseq/pipeline/build_report.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <exception>
#include <filesystem>
#include <system_error>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/folder_lock.hpp"
#include "actseq/core/message.hpp"
#include "actseq/data/dataset.hpp"

namespace actseq::pipeline {

LoadAverage load_average() {
  LoadAverage load{0, 0, 0};
  if (::getloadavg(load.data(), 3) != 3) load = {0, 0, 0};
  return load;
}

void write_build_report(const std::filesystem::path& out, nlohmann::json fields, const LoadAverage& load_at_start) {
  const PeakMemory memory = peak_memory();
  fields["peak_rss_mib"] = {{"self", memory.self_mib}, {"largest_child", memory.children_mib}};
  fields["load_average_start"] = load_at_start;
  fields["load_average_end"] = load_average();
  fields["cores"] = ::sysconf(_SC_NPROCESSORS_ONLN);
  write_file_atomically(out / "build_report.json", fields.dump(2) + "\n");
}

data::DatasetStats write_dataset_stats(const std::filesystem::path& out) {
  const data::DatasetReader reader(out);
  data::DatasetStats stats = data::compute_stats(reader);
  data::write_stats(stats, out / "stats");
  return stats;
}

namespace {

// True when `out` holds a shard: a build that failed before writing one leaves nothing worth resuming.
bool holds_a_shard(const std::filesystem::path& out) {
  std::error_code ec;
  for (std::filesystem::recursive_directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".bin" && it->path().filename().string().starts_with("shard-")) return true;
  return false;
}

// Empties `out` but for its lock file, which the caller still holds.
void remove_all_but_the_lock(const std::filesystem::path& out) {
  std::error_code ec;
  for (const std::filesystem::directory_entry& entry : std::filesystem::directory_iterator(out, ec))
    if (entry.path().filename() != FolderLock::file_name) std::filesystem::remove_all(entry.path(), ec);
}

}  // namespace

void build_or_leave_nothing(const std::filesystem::path& out, const std::function<void()>& build) {
  if (out.empty()) throw ConfigError("no output folder given");
  std::error_code ec;
  // Made here, before the lock, so that only a folder this call made is ever removed (the lock then never removes it).
  const bool created_out = std::filesystem::create_directories(out, ec);
  if (ec) throw IoError(fmt::format("cannot create {}: {}", quote_for_message(out.string()), ec.message()));
  std::exception_ptr failure;
  try {
    const FolderLock lock(out);  // a second build into the same folder is refused here, before it touches anything
    try {
      build();
    } catch (...) {
      failure = std::current_exception();
      if (created_out && !holds_a_shard(out)) remove_all_but_the_lock(out);
    }
  } catch (...) {
    failure = std::current_exception();
  }
  if (!failure) return;
  // Removes only an empty folder: one that another build has locked since holds its lock file and stays.
  if (created_out) std::filesystem::remove(out, ec);
  std::rethrow_exception(failure);
}

ArgoverseBuildSession run_argoverse_build(const ArgoverseBuildOptions& options, const BuildProgressCallback& progress) {
  const LoadAverage load_at_start = load_average();
  options.validate();  // before the folder is made or locked
  ArgoverseBuildSession session;
  // The report and the stats are written under the lock too: a second build never sees them half written.
  build_or_leave_nothing(options.out, [&] {
    session.build = build_argoverse_dataset(options, progress);
    const ArgoverseBuildReport& report = session.build;
    std::uint64_t files = 0;
    for (const auto& [split, n] : report.files_per_split) files += n;
    write_build_report(options.out,
                       {{"source", "argoverse1"},
                        {"files", files},
                        {"files_read", report.files_read},
                        {"units", report.units},
                        {"units_built", report.units_built},
                        {"samples_written", report.samples_written},
                        {"unreadable_files", report.file_errors.size()},
                        {"test_obs_files_not_used", report.test_obs_files},
                        {"threads", options.threads},
                        {"seconds", report.seconds}},
                       load_at_start);
    session.stats = write_dataset_stats(options.out);
  });
  return session;
}

}  // namespace actseq::pipeline
