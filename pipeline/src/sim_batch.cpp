#include "actseq/pipeline/sim_batch.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string_view>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"
#include "actseq/data/action.hpp"
#include "actseq/map/readers.hpp"

extern char** environ;

namespace actseq::pipeline {

namespace fs = std::filesystem;

void SimBatchOptions::validate() const {
  if (seeds.empty()) throw ConfigError("no seeds given");
  if (jobs == 0) throw ConfigError("jobs must be at least 1");
  if (!fs::exists(actseq_binary)) throw ConfigError("actseq binary not found: " + actseq_binary.string());
  if (!fs::exists(scenario)) throw ConfigError("scenario file not found: " + scenario.string());
  if (duration_s && !(*duration_s > 0)) throw ConfigError("duration must be positive");
}

namespace {

struct Child {
  pid_t pid;
  std::uint64_t seed;
  fs::path dir;
  fs::path log;
};

Child spawn_run(const SimBatchOptions& options, std::uint64_t seed, const fs::path& dir) {
  fs::create_directories(dir.parent_path());
  const fs::path log = dir.string() + ".log";
  std::vector<std::string> args = {options.actseq_binary.string(), "sim", "run", "--scenario",
                                   options.scenario.string(), "--seed", std::to_string(seed),
                                   // the check adds its own noise per level to one noise-free recording
                                   "--noise", "0", "--bias", "0", "--drop", "0", "--out", dir.string()};
  if (options.duration_s) {
    args.push_back("--duration");
    args.push_back(fmt::format("{}", *options.duration_s));
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw ExternalError(fmt::format("cannot start {}: {}", argv[0], std::strerror(rc)));
  return {pid, seed, dir, log};
}

std::string last_error_line(const fs::path& log) {
  std::string text;
  try {
    text = read_file(log);
  } catch (const Error&) {
    return "(no log)";
  }
  std::string last;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line(text.data() + pos, end - pos);
    if (line.find("error") != std::string_view::npos) last = line;
    pos = end + 1;
  }
  return last.empty() ? "(see " + log.string() + ")" : last;
}

}  // namespace

std::vector<fs::path> run_seeds(const SimBatchOptions& options, const fs::path& work_dir) {
  options.validate();
  std::vector<fs::path> dirs;
  std::vector<std::pair<std::uint64_t, fs::path>> pending;
  for (std::uint64_t seed : options.seeds) {
    const fs::path dir = work_dir / fmt::format("seed-{}", seed);
    dirs.push_back(dir);
    if (fs::exists(dir / "manifest.json")) {
      if (!options.quiet)
        std::cerr << fmt::format("sim: seed {} already simulated in {}, reused\n", seed, dir.string());
      continue;
    }
    pending.emplace_back(seed, dir);
  }
  std::vector<Child> running;
  std::size_t next = 0, done = 0;
  std::string failure;
  while (next < pending.size() || !running.empty()) {
    while (failure.empty() && next < pending.size() && running.size() < options.jobs) {
      running.push_back(spawn_run(options, pending[next].first, pending[next].second));
      ++next;
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) throw ExternalError(std::string("waitpid failed: ") + std::strerror(errno));
    for (auto it = running.begin(); it != running.end(); ++it) {
      if (it->pid != pid) continue;
      ++done;
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        if (failure.empty())
          failure = fmt::format("simulation of seed {} failed: {}", it->seed, last_error_line(it->log));
      } else if (!options.quiet) {
        std::cerr << fmt::format("sim: seed {} done ({}/{})\n", it->seed, done, pending.size());
      }
      running.erase(it);
      break;
    }
  }
  if (!failure.empty()) throw ExternalError(failure);
  return dirs;
}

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

}  // namespace actseq::pipeline
