#include "actseq/pipeline/dataset_build_argoverse.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/map/readers.hpp"

namespace actseq::pipeline {

namespace fs = std::filesystem;

void ArgoverseBuildOptions::validate() const {
  sample.validate();
  if (files_per_unit == 0) throw ConfigError("files per unit must be at least 1");
  if (!fs::is_directory(root)) throw ConfigError("Argoverse folder not found: " + root.string());
  if (!fs::is_directory(maps_dir)) throw ConfigError("map folder not found: " + maps_dir.string());
  if (out.empty()) throw ConfigError("no output folder given");
}

namespace {

// One map per city: the file and, once a worker needs it, the lane graph (read once, shared read-only).
class CityMaps {
 public:
  explicit CityMaps(const fs::path& dir) {
    for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
      if (!entry.is_regular_file() || entry.path().extension() != ".xml") continue;
      const std::string city = map::argoverse_city_from_filename(entry.path());
      if (city.empty()) continue;
      if (const auto it = maps_.find(city); it != maps_.end())
        throw ConfigError(fmt::format("two maps for city {} in {}: {} and {}", city, dir.string(),
                                      it->second->path.filename().string(), entry.path().filename().string()));
      auto slot = std::make_unique<Slot>();
      slot->path = entry.path();
      maps_.emplace(city, std::move(slot));
    }
    if (maps_.empty())
      throw ConfigError("no Argoverse 1 vector maps (pruned_argoverse_<CITY>_<ID>_vector_map.xml) in " + dir.string());
  }

  // Throws ConfigError naming the file and the cities that have maps.
  const map::LaneGraph& graph(const std::string& city, const std::string& file) {
    const auto it = maps_.find(city);
    if (it == maps_.end()) {
      std::string known;
      for (const auto& [name, slot] : maps_) known += (known.empty() ? "" : ", ") + name;
      throw ConfigError(
          fmt::format("{}: CITY_NAME '{}' has no map in the map folder (maps for: {})", file, city, known));
    }
    Slot& slot = *it->second;
    std::call_once(slot.once, [&] { slot.graph = map::read_argoverse1_xml(slot.path); });
    return slot.graph;
  }
  std::string key(const std::string& city) const { return maps_.at(city)->path.filename().string(); }
  std::vector<fs::path> files() const {
    std::vector<fs::path> out;
    for (const auto& [city, slot] : maps_) out.push_back(slot->path);
    return out;
  }

 private:
  struct Slot {
    fs::path path;
    std::once_flag once;
    map::LaneGraph graph;
  };
  std::map<std::string, std::unique_ptr<Slot>> maps_;
};

struct Unit {
  data::BuildUnit id;
  std::string split;
  std::vector<fs::path> files;
};

struct UnitOutcome {
  std::uint64_t samples = 0;
  std::vector<std::string> file_errors;
};

UnitOutcome build_unit(data::DatasetWriter& writer, const Unit& unit, CityMaps& maps,
                       const ArgoverseBuildOptions& options, const std::function<void()>& file_done) {
  UnitOutcome outcome;
  data::UnitWriter shard = writer.begin_unit(unit.id, unit.split);
  for (const fs::path& file : unit.files) {
    data::Scene scene;
    try {
      scene = data::read_argoverse_csv(file);
    } catch (const InputError& e) {
      shard.add_excluded("unreadable CSV file");
      outcome.file_errors.push_back(e.what());
      file_done();
      continue;
    }
    const map::LaneGraph& graph = maps.graph(scene.city, file.string());
    // Relative to ROOT ("train/data/1.csv"): train and val both have a 1.csv.
    const std::string scene_name = (fs::path(unit.split) / "data" / file.filename()).generic_string();
    const WindowSampler sampler(graph, scene, scene_name, maps.key(scene.city), options.sample);
    outcome.samples += add_scene_samples(shard, sampler, scene, options.agents, options.sample.window);
    file_done();
  }
  shard.commit();
  return outcome;
}

std::string input_fingerprint(const fs::path& root, const std::vector<Unit>& units) {
  data::Fnv1a64 hash;
  for (const Unit& unit : units)
    for (const fs::path& file : unit.files)
      hash.update(fmt::format("{}|{}\n", fs::relative(file, root).generic_string(), fs::file_size(file)));
  return data::to_hex(hash.value());
}

std::string file_checksum(const fs::path& path) { return data::to_hex(data::fnv1a64(read_file(path))); }

}  // namespace

std::vector<fs::path> list_argoverse_files(const fs::path& split_data_dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(split_data_dir)) return files;
  for (const fs::directory_entry& entry : fs::directory_iterator(split_data_dir))
    if (entry.is_regular_file() && entry.path().extension() == ".csv") files.push_back(entry.path());
  std::sort(files.begin(), files.end(), input_file_order);
  return files;
}

ArgoverseBuildReport build_argoverse_dataset(const ArgoverseBuildOptions& options,
                                             const BuildProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  ArgoverseBuildReport report;
  report.test_obs_files = list_argoverse_files(options.root / "test_obs" / "data").size();

  std::vector<Unit> units;
  for (const std::string split : {"train", "val"}) {
    const std::vector<fs::path> files = list_argoverse_files(options.root / split / "data");
    if (files.empty()) continue;
    report.files_per_split[split] = files.size();
    for (std::size_t begin = 0; begin < files.size(); begin += options.files_per_unit) {
      const std::size_t end = std::min(files.size(), begin + options.files_per_unit);
      units.push_back({data::BuildUnit{static_cast<std::uint32_t>(units.size())}, split,
                       std::vector<fs::path>(files.begin() + static_cast<std::ptrdiff_t>(begin),
                                             files.begin() + static_cast<std::ptrdiff_t>(end))});
    }
  }
  if (units.empty())
    throw ConfigError(fmt::format("no CSV files in {0}/train/data or {0}/val/data (Argoverse 1 forecasting layout)",
                                  options.root.string()));
  CityMaps maps(options.maps_dir);
  std::size_t input_files = 0;
  for (const Unit& u : units) input_files += u.files.size();

  data::DatasetBuildOptions build;
  build.unit_count = static_cast<std::uint32_t>(units.size());
  build.window = options.sample.window;
  build.parameters = {
      {"source", "argoverse1"},
      {"inputs", fmt::format("{} files, fingerprint {}", input_files, input_fingerprint(options.root, units))},
      {"agents", options.agents == labeler::AgentSelection::focal ? "focal" : "all"},
      {"files_per_unit", std::to_string(options.files_per_unit)},
      {"neighbour_radius_m", fmt::format("{}", options.sample.neighbour_radius_m)},
      {"labeler", labeler::to_json(options.sample.labeler).dump()},
  };
  for (const fs::path& map_file : maps.files())
    build.parameters["map." + map_file.filename().string()] = file_checksum(map_file);

  data::DatasetWriter writer(options.out, build);
  for (const fs::path& map_file : maps.files()) writer.add_map_file(map_file.filename().string(), map_file);
  report.units = build.unit_count;
  const std::vector<data::BuildUnit> missing = writer.missing_units();

  std::uint64_t total_files = 0;
  for (const data::BuildUnit u : missing) total_files += units[u.value()].files.size();
  std::atomic<std::uint64_t> files_done{0}, samples_done{0};
  std::mutex mutex;  // progress callback and report
  const auto file_done = [&] {
    const std::uint64_t done = ++files_done;
    if (!progress) return;
    std::lock_guard lock(mutex);
    progress({"label", done, total_files, samples_done.load()});
  };
  // Units are independent shards: any order gives the same folder; the first failing unit's error is thrown.
  parallel_for(missing.size(), options.threads, [&](std::size_t i) {
    const UnitOutcome outcome = build_unit(writer, units[missing[i].value()], maps, options, file_done);
    samples_done += outcome.samples;
    std::lock_guard lock(mutex);
    ++report.units_built;
    report.file_errors.insert(report.file_errors.end(), outcome.file_errors.begin(), outcome.file_errors.end());
  });
  std::sort(report.file_errors.begin(), report.file_errors.end());

  if (progress) progress({"finalize", files_done.load(), total_files, samples_done.load()});
  report.manifest = writer.finalize();
  report.files_read = files_done;
  report.samples_written = samples_done;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace actseq::pipeline
