#include "actseq/studies/argoverse_export.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <unordered_map>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/core/staged_outputs.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/sim/noise_json.hpp"
#include "actseq/sim/run_batch.hpp"
#include "actseq/sim/run_folder.hpp"
#include "actseq/sim/scenario.hpp"

namespace actseq::studies {

namespace fs = std::filesystem;

void ArgoverseExportOptions::validate() const {
  if (!fs::is_regular_file(scenario)) throw ConfigError("scenario file not found: " + scenario.string());
  if (out.empty()) throw ConfigError("no output folder given");
  if (train_seeds.empty() && val_seeds.empty() && test_seeds.empty()) throw ConfigError("no seeds given");
  std::set<std::uint64_t> seen;
  for (const auto* seeds : {&train_seeds, &val_seeds, &test_seeds})
    for (const std::uint64_t s : *seeds)
      if (!seen.insert(s).second)
        throw ConfigError(fmt::format("seed {} is given twice: a run belongs to one split only", s));
  if (duration_s && !(*duration_s > 0)) throw ConfigError("duration must be positive");
  noise.validate();
  window.validate();
  if (!(radius_m > 0)) throw ConfigError("radius must be positive");
  if (jobs == 0) throw ConfigError("jobs must be at least 1");
}

std::string argoverse_city_code(const std::string& scenario_name, std::uint64_t seed) {
  std::string city;
  for (const char c : scenario_name)
    if (std::isalpha(static_cast<unsigned char>(c)))
      city += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (city.empty()) city = "SUMO";
  std::string digits;  // seed in base 26, most significant first
  do {
    digits += static_cast<char>('A' + seed % 26);
    seed /= 26;
  } while (seed > 0);
  std::reverse(digits.begin(), digits.end());
  return city + digits;
}

namespace {

constexpr double kSameTime_s = 1e-6;

struct SplitOutput {
  std::string folder;  // train, val, test_obs
  bool observed_only = false;
  std::uint64_t next_file = 1;
  std::string truth_csv = "FILE,TRACK_ID,T0,LABELABLE,ACTIONS\n";
};

std::vector<data::TrackSample> samples_between(const data::Track& track, double begin_s, double end_s) {
  const auto& s = track.samples;
  const auto first = std::lower_bound(s.begin(), s.end(), begin_s, [](const auto& x, double t) { return x.t_s < t; });
  const auto last = std::upper_bound(first, s.end(), end_s, [](double t, const auto& x) { return t < x.t_s; });
  return {first, last};
}

// One window of one AGENT as an Argoverse scene (AGENT first, then AV, then OTHERS in recording order).
data::Scene window_scene(const data::Scene& recording, std::size_t agent, double t0, const std::string& city,
                         const ArgoverseExportOptions& options, bool observed_only) {
  const data::WindowSpec& w = options.window;
  const double begin_s = t0 - w.observed_span_s() - w.edge_tolerance_s - kSameTime_s;
  const double end_s = observed_only ? t0 + kSameTime_s : t0 + w.future_span_s() + w.edge_tolerance_s + kSameTime_s;
  const data::Track& target = recording.tracks[agent];
  const std::vector<data::TrackSample> agent_samples = samples_between(target, begin_s, end_s);
  const data::TrackSample anchor = data::observed_part(target, t0, w).back();

  data::Scene scene;
  scene.city = city;
  scene.tracks.push_back({target.id, data::ObjectType::agent, agent_samples});
  std::optional<std::size_t> av;
  double av_distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < recording.tracks.size(); ++i) {
    if (i == agent) continue;
    const data::Track& track = recording.tracks[i];
    if (track.samples.empty() || track.samples.back().t_s < begin_s || track.samples.front().t_s > end_s) continue;
    std::vector<data::TrackSample> samples = samples_between(track, begin_s, end_s);
    if (samples.empty()) continue;
    const auto distance = [&](const data::TrackSample& s) {
      return std::hypot(s.x_m - anchor.x_m, s.y_m - anchor.y_m);
    };
    if (std::none_of(samples.begin(), samples.end(), [&](const auto& s) { return distance(s) <= options.radius_m; }))
      continue;
    if (!data::check_target_window(track, t0, w)) {
      const auto at_t0 = data::observed_part(track, t0, w);
      const double d = distance(at_t0.back());
      if (d < av_distance) {
        av_distance = d;
        av = scene.tracks.size();
      }
    }
    scene.tracks.push_back({track.id, data::ObjectType::others, std::move(samples)});
  }
  if (av) {
    scene.tracks[*av].type = data::ObjectType::av;
    std::rotate(scene.tracks.begin() + 1, scene.tracks.begin() + static_cast<std::ptrdiff_t>(*av),
                scene.tracks.begin() + static_cast<std::ptrdiff_t>(*av) + 1);
  }
  return scene;
}

std::string truth_actions(const sim::VehicleTruthSteps& truth, double t0, const data::WindowSpec& w) {
  if (!truth.labelable) return "";
  std::vector<double> times;
  for (const auto& s : truth.samples) times.push_back(s.t_s);
  std::vector<double> grid = data::observed_grid(w, t0);
  const std::vector<double> future = data::future_grid(w, t0);
  grid.insert(grid.end(), future.begin(), future.end());
  std::string out;
  for (const data::Action a : data::labels_on_grid(times, truth.actions, grid))
    out += (out.empty() ? "" : " ") + std::string(data::to_code(a));
  return out;
}

}  // namespace

ArgoverseExportReport export_argoverse(const ArgoverseExportOptions& options) {
  // ROOT is replaced as a whole, so the scenario must not lie inside it.
  IoPaths()
      .input_file("--scenario", options.scenario)
      .output_folder("--out", options.out, FolderWrite::replaced)
      .check();
  options.validate();
  const sim::Scenario scenario = sim::read_scenario(options.scenario);
  // Exported beside ROOT and swapped in whole: an export into an old one keeps none of its stale files (which the
  // next dataset build would read), and a failed export leaves the old one as it was.
  StagedOutputs outputs;
  const fs::path root = outputs.replacement_folder(options.out);
  const fs::path work = options.work_dir.empty() ? root / ".runs" : options.work_dir;

  std::vector<std::pair<std::uint64_t, std::size_t>> runs;  // (seed, split) in export order
  std::vector<SplitOutput> splits{{"train"}, {"val"}, {"test_obs", true}};
  for (const std::uint64_t s : options.train_seeds) runs.emplace_back(s, 0);
  for (const std::uint64_t s : options.val_seeds) runs.emplace_back(s, 1);
  for (const std::uint64_t s : options.test_seeds) runs.emplace_back(s, 2);

  sim::RunBatchOptions batch;
  batch.scenario = options.scenario;
  batch.duration_s = options.duration_s;
  batch.jobs = options.jobs;
  batch.quiet = options.quiet;
  for (const auto& [seed, split] : runs) batch.seeds.push_back(seed);
  const std::vector<fs::path> dirs = sim::run_batch(batch, work);

  sim::NoiseParams noise = options.noise;  // the scenario's drivers, switched off with the export's flag
  noise.driver = scenario.driver_behaviour;
  noise.driver.enabled = noise.driver.enabled && options.noise.driver.enabled;
  ArgoverseExportReport report;
  nlohmann::json runs_json = nlohmann::json::array();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto [seed, split_index] = runs[r];
    SplitOutput& split = splits[split_index];
    const sim::TruthRun run = sim::read_truth_run(dirs[r]);
    const data::Scene recording = run.recording(noise, run.noise_seed);
    const std::string city = argoverse_city_code(scenario.name, seed);
    const std::string map_name = fmt::format("pruned_argoverse_{}_{}_vector_map.xml", city, seed);
    map::write_argoverse1_xml(run.graph, root / "map_files" / map_name);
    report.map_files.push_back(map_name);

    std::unordered_map<std::string, const sim::VehicleTruthSteps*> truth_by_id;
    for (const auto& v : run.vehicles) truth_by_id.emplace(v.id, &v);
    std::uint64_t files = 0;
    for (std::size_t agent = 0; agent < recording.tracks.size(); ++agent) {
      const data::Track& track = recording.tracks[agent];
      for (const double t0 : data::candidate_t0s(track, options.window)) {
        if (options.max_files_per_run && files >= options.max_files_per_run) break;
        if (data::check_target_window(track, t0, options.window)) {
          ++report.windows_skipped;
          continue;
        }
        const std::string file = fmt::format("{}.csv", split.next_file++);
        data::write_argoverse_csv(window_scene(recording, agent, t0, city, options, split.observed_only),
                                  root / split.folder / "data" / file);
        const sim::VehicleTruthSteps& truth = *truth_by_id.at(track.id);
        if (!truth.labelable) ++report.agent_truth_unlabelable[split.folder];
        split.truth_csv += fmt::format("{},{},{},{},{}\n", file, track.id, t0, truth.labelable ? 1 : 0,
                                       truth_actions(truth, t0, options.window));
        ++files;
      }
    }
    report.files[split.folder] += files;
    runs_json.push_back({{"seed", seed},
                         {"split", split.folder},
                         {"city", city},
                         {"map", map_name},
                         {"files", files},
                         {"lane_change_duration_s", run.lane_change_duration_s}});
    if (!options.keep_runs) {
      std::error_code ec;
      fs::remove_all(dirs[r], ec);
      fs::remove(dirs[r].string() + ".log", ec);
    }
  }
  for (const SplitOutput& split : splits)
    if (report.files.contains(split.folder))
      write_file_atomically(root / split.folder / "agent_truth.csv", split.truth_csv);
  if (!options.keep_runs) {
    std::error_code ec;
    fs::remove(work, ec);  // only when empty
  }
  const nlohmann::json manifest = {
      {"format", "actseq-argoverse-export"},
      {"scenario", scenario.name},
      {"scenario_file", options.scenario.filename().string()},
      {"duration_s", options.duration_s ? nlohmann::json(*options.duration_s) : nlohmann::json(scenario.duration_s)},
      {"stride_steps", options.window.stride_steps},
      {"radius_m", options.radius_m},
      {"max_files_per_run", options.max_files_per_run},
      {"noise", sim::to_json(options.noise, sim::DriverInNoiseJson::left_out)},
      {"runs", runs_json},
      {"files", report.files},
      {"windows_skipped_for_gaps", report.windows_skipped}};
  write_file_atomically(root / "export.json", manifest.dump(2) + "\n");
  outputs.commit();
  return report;
}

}  // namespace actseq::studies
