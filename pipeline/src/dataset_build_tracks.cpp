#include "actseq/pipeline/dataset_build_tracks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <system_error>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/pipeline/build_report.hpp"

namespace actseq::pipeline {

namespace fs = std::filesystem;

void TracksBuildOptions::validate() const {
  sample.validate();
  split.validate();
  validate_thread_count(threads, "--threads");
  if (tracks.empty()) throw ConfigError("no track CSV files given");
  if (map.empty()) throw ConfigError("no map given");
  if (!fs::exists(map)) throw ConfigError("map not found: " + map.string());
  if (out.empty()) throw ConfigError("no output folder given");
  if (!only_split.empty() && !data::valid_split_name(only_split))
    throw ConfigError(
        fmt::format("split name '{}' is not lowercase letters, digits, '_' or '-' (at most 64, not "
                    "\"maps\")",
                    only_split));
  for (const fs::path& file : tracks)
    if (!fs::is_regular_file(file)) throw ConfigError("track CSV file not found: " + file.string());
}

namespace {

// The log a map file belongs to: <log> of an Argoverse 2 "log_map_archive_<log>____PIT_city_1.json", else the name
// up to its first dot ("run7.net.xml" -> "run7").
std::string map_log_id(const fs::path& map_file) {
  static const std::regex argoverse2(R"(log_map_archive_(.*)____[A-Za-z]+_city_\d+\.json)");
  const std::string name = map_file.filename().string();
  std::smatch match;
  if (std::regex_match(name, match, argoverse2)) return match[1].str();
  return name.substr(0, name.find('.'));
}

// The maps of a build: each read once, by the first worker that needs it, and stored in the dataset then.
class TrackMaps {
 public:
  explicit TrackMaps(const fs::path& map) : single_file_(!fs::is_directory(map)) {
    if (single_file_) {
      add(map);
    } else {
      std::vector<fs::path> files;
      for (const fs::directory_entry& entry : fs::directory_iterator(map)) {
        const std::string ext = entry.path().extension().string();
        if (entry.is_regular_file() && (ext == ".xml" || ext == ".json")) files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());
      for (const fs::path& file : files) add(file);
      if (slots_.empty())
        throw ConfigError("no map files (*.xml: SUMO net or Argoverse 1; *.json: Argoverse 2) in " + map.string());
    }
  }

  // The map of one CSV file (see the header's rule); ConfigError naming the file when there is none or two.
  std::size_t choose(const fs::path& csv, const std::string& city) const {
    if (single_file_) return 0;
    std::vector<std::size_t> by_name, by_city;
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      if (slots_[i]->log_id == csv.stem().string()) by_name.push_back(i);
      if (!city.empty() && slots_[i]->city == city) by_city.push_back(i);
    }
    const std::vector<std::size_t>& found = by_name.empty() ? by_city : by_name;
    if (found.size() == 1) return found.front();
    const std::string names = [&] {
      std::string list;
      for (const std::size_t i : found) list += (list.empty() ? "" : ", ") + slots_[i]->path.filename().string();
      return list;
    }();
    if (found.empty())
      throw ConfigError(
          fmt::format("{}: no map in the map folder is named after '{}' or is the one map of CITY_NAME "
                      "'{}' (give --map FILE, or name the map after the CSV)",
                      csv.string(), csv.stem().string(), city));
    throw ConfigError(
        fmt::format("{}: {} maps fit it ({}); name one after the CSV", csv.string(), found.size(), names));
  }

  // Reads the map on first use and stores it in the dataset under its file name.
  const map::LoadedMap& load(std::size_t i, data::DatasetWriter& writer) {
    Slot& slot = *slots_.at(i);
    std::call_once(slot.once, [&] {
      slot.loaded = std::make_unique<map::LoadedMap>(map::read_map(slot.path));
      writer.add_map_file(key(i), slot.path);
    });
    return *slot.loaded;
  }

  std::string key(std::size_t i) const { return slots_.at(i)->path.filename().string(); }

  // For build.json: every map file's name and content checksum (a folder), or its checksum (one file); so a map edited
  // in place, even to the same size, refuses the resume instead of mixing two versions of a map in one dataset.
  std::string fingerprint() const {
    if (single_file_) return data::to_hex(data::fnv1a64(read_file(slots_.front()->path)));
    data::Fnv1a64 hash;
    for (const auto& slot : slots_)
      hash.update(
          fmt::format("{}|{}\n", slot->path.filename().string(), data::to_hex(data::fnv1a64(read_file(slot->path)))));
    return fmt::format("{} files, fingerprint {}", slots_.size(), data::to_hex(hash.value()));
  }

  // Map file name -> format, of the maps read in this session.
  std::map<std::string, std::string> formats() const {
    std::map<std::string, std::string> out;
    for (const auto& slot : slots_)
      if (slot->loaded) out[slot->path.filename().string()] = std::string(map::to_string(slot->loaded->format));
    return out;
  }

 private:
  struct Slot {
    fs::path path;
    std::string log_id;
    std::string city;
    std::once_flag once;
    std::unique_ptr<map::LoadedMap> loaded;
  };
  void add(const fs::path& file) {
    auto slot = std::make_unique<Slot>();
    slot->path = file;
    slot->log_id = map_log_id(file);
    slot->city = map::argoverse_city_from_filename(file);
    slots_.push_back(std::move(slot));
  }

  bool single_file_;
  std::vector<std::unique_ptr<Slot>> slots_;
};

// The files in unit order; two files of one name would be one scene twice.
std::vector<fs::path> unit_files(std::vector<fs::path> files) {
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    if (input_file_order(a, b) != input_file_order(b, a)) return input_file_order(a, b);
    return a < b;  // one name in two folders: a stable order until the check below refuses it
  });
  for (std::size_t i = 1; i < files.size(); ++i)
    if (files[i].filename() == files[i - 1].filename())
      throw ConfigError(fmt::format("two track files named {}: {} and {} (a file's name is its scene in the dataset)",
                                    files[i].filename().string(), files[i - 1].string(), files[i].string()));
  return files;
}

std::string split_of(const TracksBuildOptions& options, std::size_t unit) {
  return options.only_split.empty() ? options.split.split_of_run(unit) : options.only_split;
}

// Each unit's input as it was when its shard was written (OUT/.inputs/unit-N.txt, written before the shard): build.json
// names the files only, so a file fixed after a bad row resumes the build, and a file changed after its shard was
// written (even to the same size) is built again instead of kept stale.
class UnitInputs {
 public:
  UnitInputs(const fs::path& out, const std::vector<fs::path>& files) : dir_(out / ".inputs"), files_(files) {}

  // Name, size and content checksum of the unit's file as it is now.
  std::string current(std::size_t unit) const {
    const fs::path& file = files_.at(unit);
    const std::string contents = read_file(file);
    return fmt::format("{}|{}|{}\n", file.filename().string(), contents.size(), data::to_hex(data::fnv1a64(contents)));
  }
  void record(std::size_t unit, const std::string& fingerprint) const {
    write_file_atomically(path(unit), fingerprint);
  }

  // Removes the shard of every unit whose file is not the one it was built from; returns how many.
  std::uint32_t drop_changed(data::DatasetWriter& writer) const {
    std::uint32_t dropped = 0;
    for (std::size_t u = 0; u < files_.size(); ++u) {
      if (fs::exists(path(u)) && read_file(path(u)) == current(u)) continue;
      dropped += writer.drop_unit(data::BuildUnit{static_cast<std::uint32_t>(u)}) ? 1 : 0;
    }
    return dropped;
  }

 private:
  fs::path path(std::size_t unit) const { return dir_ / fmt::format("unit-{:06}.txt", unit); }
  fs::path dir_;
  const std::vector<fs::path>& files_;
};

}  // namespace

TracksBuildReport build_tracks_dataset(const TracksBuildOptions& options, const BuildProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  const std::vector<fs::path> files = unit_files(options.tracks);
  TrackMaps maps(options.map);
  TracksBuildReport report;
  for (std::size_t u = 0; u < files.size(); ++u) ++report.files_per_split[split_of(options, u)];

  data::Fnv1a64 inputs;
  for (const fs::path& file : files) inputs.update(file.filename().string() + "\n");
  data::DatasetBuildOptions build;
  build.unit_count = static_cast<std::uint32_t>(files.size());
  build.window = options.sample.window;
  build.parameters = {
      {"source", "tracks"},
      {"inputs", fmt::format("{} files, names fingerprint {}", files.size(), data::to_hex(inputs.value()))},
      {"map", fmt::format("{} {}", fs::is_directory(options.map) ? "folder" : "file", maps.fingerprint())},
      {"agents", options.agents == labeler::AgentSelection::focal ? "focal" : "all"},
      {"split", options.only_split.empty() ? fmt::format("train={},val={},test={} by file", options.split.train,
                                                         options.split.val, options.split.test)
                                           : "every file in " + options.only_split},
      {"stride_steps", std::to_string(options.sample.window.stride_steps)},
      {"neighbour_radius_m", fmt::format("{}", options.sample.neighbour_radius_m)},
      {"labeler", labeler::to_json(options.sample.labeler).dump()},
  };
  data::DatasetWriter writer(options.out, build);
  report.units = build.unit_count;
  const UnitInputs unit_inputs(options.out, files);
  report.files_changed = unit_inputs.drop_changed(writer);
  const std::vector<data::BuildUnit> missing = writer.missing_units();

  // A unit per file: with fewer files to build than threads, each file's tracks share the rest.
  const unsigned threads = resolve_thread_count(options.threads);
  const auto missing_count = static_cast<unsigned>(std::max<std::size_t>(missing.size(), 1));
  const unsigned threads_per_file = std::max(1u, threads / missing_count);
  std::atomic<std::uint64_t> files_done{0}, samples_done{0}, tracks_read{0};
  std::mutex mutex;  // progress callback and report
  parallel_for(missing.size(), threads, [&](std::size_t i) {
    const data::BuildUnit unit = missing[i];
    const fs::path& file = files[unit.value()];
    // Taken before the file is read: a file changed while it is read is recorded as it was before, so built again.
    const std::string input = unit_inputs.current(unit.value());
    const data::Scene scene = data::read_argoverse_csv(file);  // InputError naming file and line
    const std::size_t map_index = maps.choose(file, scene.city);
    const map::LoadedMap& loaded = maps.load(map_index, writer);
    const WindowSampler sampler(loaded.graph, scene, file.filename().string(), maps.key(map_index), options.sample);
    unit_inputs.record(unit.value(), input);
    data::UnitWriter shard = writer.begin_unit(unit, split_of(options, unit.value()));
    const std::uint64_t samples =
        add_scene_samples(shard, sampler, scene, options.agents, options.sample.window, threads_per_file);
    shard.commit();
    tracks_read += scene.tracks.size();
    samples_done += samples;
    const std::uint64_t done = ++files_done;
    std::lock_guard lock(mutex);
    ++report.units_built;
    if (progress) progress({"label", done, missing.size(), samples_done.load()});
  });

  if (progress) progress({"finalize", files_done.load(), missing.size(), samples_done.load()});
  report.manifest = writer.finalize();
  report.map_formats = maps.formats();
  report.tracks_read = tracks_read;
  report.samples_written = samples_done;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

TracksBuildSession run_tracks_build(const TracksBuildOptions& options, const BuildProgressCallback& progress) {
  const LoadAverage load_at_start = load_average();
  options.validate();  // before the folder is made or locked
  TracksBuildSession session;
  // The report and the stats are written under the lock too: a second build never sees them half written.
  build_or_leave_nothing(options.out, [&] {
    session.build = build_tracks_dataset(options, progress);
    const TracksBuildReport& report = session.build;
    write_build_report(options.out,
                       {{"source", "tracks"},
                        {"files", options.tracks.size()},
                        {"files_per_split", report.files_per_split},
                        {"maps_read", report.map_formats},
                        {"units", report.units},
                        {"units_built", report.units_built},
                        {"files_changed_since_built", report.files_changed},
                        {"tracks_read", report.tracks_read},
                        {"samples_written", report.samples_written},
                        {"threads", options.threads},
                        {"seconds", report.seconds}},
                       load_at_start);
    session.stats = write_dataset_stats(options.out);
  });
  return session;
}

}  // namespace actseq::pipeline
