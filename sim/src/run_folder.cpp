// Run folder reader: the CSV files and manifest that write_run (run_outputs.cpp) writes, read back strictly.
#include "actseq/sim/run_folder.hpp"

#include <fmt/format.h>

#include <map>
#include <nlohmann/json.hpp>
#include <string_view>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"
#include "actseq/map/readers.hpp"

namespace actseq::sim {

namespace fs = std::filesystem;

namespace {

// Splits one CSV line on commas, honouring double quotes (vehicles.csv quotes its SEQUENCE column).
std::vector<std::string_view> split_csv(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  bool quoted = false;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i < line.size() && line[i] == '"') quoted = !quoted;
    if (i == line.size() || (line[i] == ',' && !quoted)) {
      std::string_view f = line.substr(start, i - start);
      if (f.size() >= 2 && f.front() == '"' && f.back() == '"') f = f.substr(1, f.size() - 2);
      fields.push_back(f);
      start = i + 1;
    }
  }
  return fields;
}

template <typename RowFn>
void for_each_row(const fs::path& path, std::string_view expected_header, RowFn&& row) {
  const std::string text = read_file(path);
  std::size_t pos = 0;
  long line_no = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_no;
    pos = end + 1;
    if (line_no == 1) {
      if (line != expected_header)
        throw InputError(path.string(), 1, fmt::format("expected header {}", expected_header));
      continue;
    }
    if (line.empty()) continue;
    row(split_csv(line), line_no);
  }
  if (line_no == 0) throw InputError(path.string(), std::nullopt, "empty file");
}

}  // namespace

TruthRun read_truth_run(const fs::path& dir) {
  TruthRun run;
  run.dir = dir;
  const fs::path manifest_path = dir / "manifest.json";
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(read_file(manifest_path));
    run.scenario_name = manifest.at("scenario").get<std::string>();
    run.seed = manifest.at("seed").get<std::uint64_t>();
    run.noise_seed = manifest.at("derived_seeds").at("noise").get<std::uint64_t>();
    run.lane_change_duration_s = manifest.at("lane_change_duration_s").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(manifest_path.string(), std::nullopt, std::string("bad manifest: ") + e.what());
  }
  run.graph = map::read_sumo_net(dir / "map.net.xml");

  std::map<std::string, std::size_t, std::less<>> index;
  const fs::path vehicles_path = dir / "vehicles.csv";
  for_each_row(vehicles_path, "TRACK_ID,TYPE,VCLASS,LENGTH,SAMPLES,LABELABLE,REASON,SEQUENCE",
               [&](const std::vector<std::string_view>& f, long line) {
                 if (f.size() != 8) throw InputError(vehicles_path.string(), line, "expected 8 fields");
                 VehicleTruthSteps v;
                 v.id = std::string(f[0]);
                 v.labelable = f[5] == "1";
                 v.reason = std::string(f[6]);
                 if (!index.emplace(v.id, run.vehicles.size()).second)
                   throw InputError(vehicles_path.string(), line, "duplicate vehicle " + v.id);
                 run.vehicles.push_back(std::move(v));
               });
  const fs::path truth_path = dir / "truth.csv";
  for_each_row(truth_path, "TRACK_ID,TIMESTAMP,X,Y,LANE_ID,ACTION",
               [&](const std::vector<std::string_view>& f, long line) {
                 if (f.size() != 6) throw InputError(truth_path.string(), line, "expected 6 fields");
                 const auto it = index.find(f[0]);
                 if (it == index.end())
                   throw InputError(truth_path.string(), line, "vehicle not in vehicles.csv: " + std::string(f[0]));
                 VehicleTruthSteps& v = run.vehicles[it->second];
                 const auto t = parse_finite_double(f[1]), x = parse_finite_double(f[2]), y = parse_finite_double(f[3]);
                 if (!t || !x || !y) throw InputError(truth_path.string(), line, "bad number");
                 if (!v.samples.empty() && *t <= v.samples.back().t_s)
                   throw InputError(truth_path.string(), line, "non-increasing timestamp for " + v.id);
                 v.samples.push_back({*t, *x, *y});
                 v.lanes.push_back(run.graph.find(f[4]));
                 if (v.labelable) {
                   const auto action = data::parse_action(f[5]);
                   if (!action) throw InputError(truth_path.string(), line, "bad ACTION '" + std::string(f[5]) + "'");
                   v.actions.push_back(*action);
                 }
               });
  return run;
}

data::Scene TruthRun::noise_free_scene() const {
  data::Scene scene;
  scene.source = (dir / "truth.csv").string();
  scene.city = scenario_name;
  for (const auto& v : vehicles) scene.tracks.push_back({v.id, data::ObjectType::others, v.samples});
  return scene;
}

std::vector<TrackLanes> TruthRun::truth_lanes() const {
  std::vector<TrackLanes> out;
  out.reserve(vehicles.size());
  for (const auto& v : vehicles) out.push_back(v.lanes);
  return out;
}

data::Scene TruthRun::recording(const NoiseParams& noise, std::uint64_t seed) const {
  return make_recording(noise_free_scene(), truth_lanes(), graph, noise, seed);
}

}  // namespace actseq::sim
