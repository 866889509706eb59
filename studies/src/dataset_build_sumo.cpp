#include "actseq/studies/dataset_build_sumo.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/folder_lock.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/sim/run_batch.hpp"
#include "actseq/sim/run_folder.hpp"
#include "actseq/sim/scenario.hpp"

namespace actseq::studies {

namespace fs = std::filesystem;
using nlohmann::json;

void SumoBuildOptions::validate() const {
  if (scenarios.empty()) throw ConfigError("no scenario given");
  for (const fs::path& s : scenarios)
    if (!fs::is_regular_file(s)) throw ConfigError("scenario file not found: " + s.string());
  if (train_samples == 0) throw ConfigError("--samples must be at least 1");
  split.validate();
  if (duration_s && !(*duration_s > 0)) throw ConfigError("duration must be positive");
  noise.validate();
  sample.validate();
  mining.validate();
  if (out.empty()) throw ConfigError("no output folder given");
  if (jobs == 0) throw ConfigError("jobs must be at least 1");
  validate_thread_count(threads, "--threads");
  if (max_runs == 0) throw ConfigError("max runs must be at least 1");
}

void MiningCounts::merge(const MiningCounts& o) {
  runs += o.runs;
  windows += o.windows;
  excluded += o.excluded;
  labelable += o.labelable;
  kept_maneuver += o.kept_maneuver;
  kept_cruise += o.kept_cruise;
  mined_out += o.mined_out;
  for (std::size_t i = 0; i < data::action_count; ++i) {
    labeler_all[i] += o.labeler_all[i];
    labeler_kept[i] += o.labeler_kept[i];
    truth_kept[i] += o.truth_kept[i];
  }
}

namespace {

json to_json(const MiningCounts& c) {
  return {{"runs", c.runs},
          {"windows", c.windows},
          {"excluded", c.excluded},
          {"labelable", c.labelable},
          {"kept_maneuver", c.kept_maneuver},
          {"kept_cruise", c.kept_cruise},
          {"mined_out", c.mined_out},
          {"labeler_all", c.labeler_all},
          {"labeler_kept", c.labeler_kept},
          {"truth_kept", c.truth_kept}};
}

MiningCounts mining_from_json(const json& j) {
  MiningCounts c;
  c.runs = j.at("runs").get<std::uint64_t>();
  c.windows = j.at("windows").get<std::uint64_t>();
  c.excluded = j.at("excluded").get<std::uint64_t>();
  c.labelable = j.at("labelable").get<std::uint64_t>();
  c.kept_maneuver = j.at("kept_maneuver").get<std::uint64_t>();
  c.kept_cruise = j.at("kept_cruise").get<std::uint64_t>();
  c.mined_out = j.at("mined_out").get<std::uint64_t>();
  c.labeler_all = j.at("labeler_all").get<pipeline::ActionCounts>();
  c.labeler_kept = j.at("labeler_kept").get<pipeline::ActionCounts>();
  c.truth_kept = j.at("truth_kept").get<pipeline::ActionCounts>();
  return c;
}

// What a staged unit contributed (unit-info/unit-N.json).
struct UnitInfo {
  std::string split;
  std::uint64_t samples = 0;
  MiningCounts mining;
};

std::string shard_name(data::BuildUnit unit) { return fmt::format("shard-{:06}.bin", unit.value()); }

// netconvert's header comment holds the date and local paths: the stored map starts at <net>, so the dataset's
// bytes do not depend on when or where it was built.
std::string without_generator_comment(const std::string& net_xml) {
  const std::size_t net = net_xml.find("<net ");
  if (net == std::string::npos) return net_xml;
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out.append(net_xml, net, std::string::npos);
  return out;
}

// Unit numbers (sorted) as an sbatch --array list: "3,7-9".
std::string array_ranges(const std::vector<std::uint32_t>& units) {
  std::string out;
  for (std::size_t i = 0; i < units.size();) {
    std::size_t j = i;
    while (j + 1 < units.size() && units[j + 1] == units[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += j == i ? fmt::format("{}", units[i]) : fmt::format("{}-{}", units[i], units[j]);
    i = j + 1;
  }
  return out;
}

class Build {
 public:
  Build(const SumoBuildOptions& options, const pipeline::BuildProgressCallback& progress)
      : options_(options),
        progress_(progress),
        plan_(options.scenarios.size(), options.first_seed, options.split, options.max_runs, options.train_samples) {
    for (const fs::path& file : options_.scenarios) {
      const sim::Scenario scenario = sim::read_scenario(file);
      if (std::find(names_.begin(), names_.end(), scenario.name) != names_.end())
        throw ConfigError(fmt::format("two scenarios are named '{}' (runs would share scene names)", scenario.name));
      names_.push_back(scenario.name);
      drivers_.push_back(scenario.driver_behaviour);
      drivers_.back().enabled = drivers_.back().enabled && options_.noise.driver.enabled;
      fingerprints_.push_back(data::to_hex(data::fnv1a64(read_file(file))));
    }
    work_ = options_.work_dir.empty() ? options_.out / ".work" : options_.work_dir;
  }

  SumoBuildReport run() {
    const auto start = std::chrono::steady_clock::now();
    SumoBuildReport report;
    report.scenario_names = names_;
    const std::map<std::string, std::string> final_parameters = parameters(true);
    refuse_other_build(final_parameters);
    if (auto done = finished_build(final_parameters)) {
      report = std::move(*done);
      report.scenario_names = names_;
      report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return report;
    }

    const data::DatasetBuildOptions stage_options = staging_options();
    data::DatasetWriter stage(stage_dir(), stage_options);
    report.runs_imported = import_units_staged_alone(stage);

    std::vector<UnitInfo> infos;  // units 0 .. infos.size() - 1, in order
    std::uint64_t train_samples = 0;
    std::uint32_t cycle = 0;
    while (true) {
      if (!plan_.has_cycle(cycle))
        throw ConfigError(
            fmt::format("{} train samples after {} runs per scenario, fewer than the {} asked for "
                        "(raise --max-runs or lower --samples)",
                        train_samples, plan_.runs_per_scenario_before(cycle), options_.train_samples));
      std::vector<SumoRun> pending;
      for (const SumoRun& run : plan_.runs_of_cycle(cycle)) {
        std::optional<UnitInfo> info = staged_info(stage, stage_dir(), run);
        if (!info) pending.push_back(run);
        infos.push_back(info.value_or(UnitInfo{}));
      }
      if (!pending.empty() && !options_.simulate) refuse_unstaged(pending, cycle, train_samples);
      if (!pending.empty()) build_cycle(stage, pending, infos, report, train_samples);
      std::uint64_t cycle_train = 0;
      for (std::uint32_t u = cycle * plan_.units_per_cycle(); u < plan_.units_through(cycle); ++u)
        if (infos[u].split == "train") cycle_train += infos[u].samples;
      train_samples += cycle_train;
      const CycleEnd end = plan_.after_cycle(train_samples, cycle_train);
      if (end == CycleEnd::complete) break;
      if (end == CycleEnd::no_train_samples)
        throw ConfigError(
            fmt::format("round {} of the scenarios gave no train samples: the build would never reach "
                        "{} (check the scenario durations and the mining rule)",
                        cycle, options_.train_samples));
      ++cycle;
    }
    const std::uint32_t unit_count = plan_.units_through(cycle);

    if (progress_) progress_({"finalize", train_samples, options_.train_samples, report.samples_written});
    data::DatasetBuildOptions final_options = stage_options;
    final_options.unit_count = unit_count;
    final_options.parameters = final_parameters;
    data::DatasetWriter writer(options_.out, final_options);
    for (std::uint32_t u = 0; u < unit_count; ++u) {
      const SumoRun plan = plan_.run_of(data::BuildUnit{u});
      writer.add_map_file(map_key(plan), work_ / "stage" / "maps" / map_key(plan));
      // A stage from before signal records has none for its runs: their samples read as "signals unknown".
      if (const fs::path signals = work_ / "stage" / "signals" / (map_key(plan) + ".csv"); fs::exists(signals))
        writer.add_signals(map_key(plan), read_file(signals));
      if (writer.has_unit(plan.unit)) continue;
      link_or_copy(work_ / "stage" / plan.split / shard_name(plan.unit),
                   options_.out / plan.split / shard_name(plan.unit));
    }
    report.manifest = writer.finalize();
    report.units = unit_count;
    for (std::uint32_t u = 0; u < unit_count; ++u) report.mining[infos[u].split].merge(infos[u].mining);
    for (std::uint32_t u = unit_count; u < plan_.max_units(); ++u)
      if (fs::exists(work_ / "stage" / "unit-info" / info_name(data::BuildUnit{u}))) ++report.runs_beyond;
    json mining = json::object();
    for (const auto& [split, counts] : report.mining) mining[split] = to_json(counts);
    write_file_atomically(options_.out / "mining.json", mining.dump(2) + "\n");
    write_file_atomically(options_.out / "mining.md", format_mining_markdown(report.mining));
    if (!options_.keep_work) {
      fs::remove_all(work_ / "stage");
      fs::remove_all(work_ / "runs");
      fs::remove_all(work_ / "units");
      std::error_code ec;
      fs::remove(work_, ec);  // only when empty: a --work folder may hold other things
    }
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  }

  SumoUnitReport stage_one(data::BuildUnit unit) {
    if (unit.value() >= plan_.max_units())
      throw ConfigError(
          fmt::format("unit {} is beyond the build's {} units (--max-runs {} per scenario, in whole rounds)",
                      unit.value(), plan_.max_units(), options_.max_runs));
    refuse_other_build(parameters(true));
    const SumoRun plan = plan_.run_of(unit);
    SumoUnitReport report{unit, names_[plan.scenario], plan.seed, plan.split, 0, false, unit_dir(unit)};
    const FolderLock lock(report.folder, "staged");  // the same task submitted twice waits for nobody: refused
    data::DatasetWriter stage(report.folder, staging_options());
    if (const std::optional<UnitInfo> info = staged_info(stage, report.folder, plan)) {
      report.samples = info->samples;
      report.already_staged = true;
      return report;
    }
    const fs::path runs = report.folder / "runs" / names_[plan.scenario];
    sim::RunBatchOptions batch;
    batch.scenario = options_.scenarios[plan.scenario];
    batch.duration_s = options_.duration_s;
    batch.jobs = 1;
    batch.quiet = options_.quiet;
    batch.seeds = {plan.seed};
    sim::run_batch(batch, runs);
    report.samples = build_unit(stage, report.folder, plan, runs / fmt::format("seed-{}", plan.seed)).samples;
    if (!options_.keep_work) fs::remove_all(report.folder / "runs");
    return report;
  }

  std::string units_of_rounds(std::uint32_t rounds) const {
    if (rounds == 0 || !plan_.has_cycle(rounds - 1))
      throw ConfigError(fmt::format("rounds must be 1 .. {} (--max-runs {} per scenario)",
                                    plan_.max_units() / plan_.units_per_cycle(), options_.max_runs));
    return fmt::format("0-{}", plan_.units_through(rounds - 1) - 1);
  }

 private:
  fs::path stage_dir() const { return work_ / "stage"; }
  fs::path unit_dir(data::BuildUnit unit) const { return work_ / "units" / fmt::format("unit-{:06}", unit.value()); }

  // The stage holds every unit --max-runs allows and no target N: a resumed build with a larger N goes on.
  data::DatasetBuildOptions staging_options() const {
    data::DatasetBuildOptions stage_options;
    stage_options.unit_count = plan_.max_units();
    stage_options.window = options_.sample.window;
    stage_options.parameters = parameters(false);
    return stage_options;
  }

  // Units staged alone (stage_sumo_unit: a Slurm array's tasks) join the stage: the shard verified (a damaged one
  // is dropped there, so its unit counts as missing), then the info, map and signals, the shard last.
  std::uint32_t import_units_staged_alone(data::DatasetWriter& stage) const {
    std::uint32_t imported = 0;
    const fs::path units = work_ / "units";
    if (!fs::is_directory(units)) return imported;
    std::vector<data::BuildUnit> found;
    for (const fs::directory_entry& entry : fs::directory_iterator(units)) {
      const std::string name = entry.path().filename().string();
      std::uint32_t u = 0;
      const char* digits = name.data() + 5;
      if (!entry.is_directory() || !name.starts_with("unit-") || name.size() != 11 ||
          std::from_chars(digits, name.data() + name.size(), u).ptr != name.data() + name.size() ||
          u >= plan_.max_units())
        continue;
      found.push_back(data::BuildUnit{u});
    }
    std::sort(found.begin(), found.end());
    for (const data::BuildUnit unit : found) {
      const SumoRun plan = plan_.run_of(unit);
      if (staged_info(stage, stage_dir(), plan)) continue;
      data::DatasetWriter alone(unit_dir(unit), staging_options());
      if (!staged_info(alone, unit_dir(unit), plan)) continue;  // a task that did not finish: the unit is missing
      stage.add_map_file(map_key(plan), unit_dir(unit) / "maps" / map_key(plan));
      if (const fs::path signals = unit_dir(unit) / "signals" / (map_key(plan) + ".csv"); fs::exists(signals))
        stage.add_signals(map_key(plan), read_file(signals));
      write_file_atomically(stage_dir() / "unit-info" / info_name(unit),
                            read_file(unit_dir(unit) / "unit-info" / info_name(unit)));
      link_or_copy(unit_dir(unit) / plan.split / shard_name(unit), stage_dir() / plan.split / shard_name(unit));
      ++imported;
    }
    return imported;
  }

  // The merge simulates nothing: it says which units to run, in sbatch --array syntax.
  [[noreturn]] void refuse_unstaged(const std::vector<SumoRun>& pending, std::uint32_t cycle,
                                    std::uint64_t train_before) const {
    std::vector<std::uint32_t> units;
    units.reserve(pending.size());
    for (const SumoRun& run : pending) units.push_back(run.unit.value());
    if (cycle > 0 && pending.size() == plan_.units_per_cycle())
      throw ConfigError(fmt::format(
          "merge: {} {} train samples, fewer than the {} asked for: stage round {} (units {}) and merge again",
          cycle == 1 ? std::string("round 0 holds") : fmt::format("rounds 0-{} hold", cycle - 1), train_before,
          options_.train_samples, cycle, array_ranges(units)));
    throw ConfigError(
        fmt::format("merge: round {} lacks units {} (not staged, or a task failed): stage them "
                    "(--unit N, one array task each) and merge again",
                    cycle, array_ranges(units)));
  }

  std::map<std::string, std::string> parameters(bool with_target) const {
    std::map<std::string, std::string> p{
        {"source", "sumo"},
        {"first_seed", std::to_string(options_.first_seed)},
        {"split",
         fmt::format("train={},val={},test={}", options_.split.train, options_.split.val, options_.split.test)},
        {"duration_s", options_.duration_s ? fmt::format("{}", *options_.duration_s) : "scenario"},
        {"noise", fmt::format("sigma={} bias={} bias_time={} drop={}", options_.noise.position_sigma_m,
                              options_.noise.bias_sigma_m, options_.noise.bias_time_constant_s,
                              options_.noise.drop_probability)},
        {"mining", options_.mining.enabled ? fmt::format("maneuver windows + cruise fraction {} (seed {})",
                                                         options_.mining.cruise_keep_fraction, options_.mining.seed)
                                           : "off"},
        {"neighbour_radius_m", fmt::format("{}", options_.sample.neighbour_radius_m)},
        {"labeler", labeler::to_json(options_.sample.labeler).dump()},
    };
    for (std::size_t s = 0; s < names_.size(); ++s)
      p[fmt::format("scenario.{}", s)] = fmt::format("{} ({}, fingerprint {})", names_[s],
                                                     options_.scenarios[s].filename().string(), fingerprints_[s]);
    // The stage holds runs whatever N is: a resumed build with a larger N goes on from where it stopped.
    if (with_target) p["train_samples"] = std::to_string(options_.train_samples);
    return p;
  }

  // Before any simulation: OUT holding a build with other options would only be refused at the end.
  void refuse_other_build(const std::map<std::string, std::string>& final_parameters) const {
    const fs::path build_file = options_.out / "build.json";
    if (!fs::exists(build_file)) return;
    std::map<std::string, std::string> stored;
    try {
      stored =
          json::parse(read_file(build_file)).at("build").at("parameters").get<std::map<std::string, std::string>>();
    } catch (const json::exception& e) {
      throw InputError(build_file.string(), std::nullopt, e.what());
    }
    if (stored == final_parameters) return;
    std::vector<std::string> differences;
    for (const auto& [key, value] : final_parameters)
      if (!stored.contains(key) || stored.at(key) != value)
        differences.push_back(
            fmt::format("{} was {}, now {}", key, stored.contains(key) ? stored.at(key) : "(none)", value));
    for (const auto& [key, value] : stored)
      if (!final_parameters.contains(key)) differences.push_back(fmt::format("{} was {}, now (none)", key, value));
    throw ConfigError(fmt::format("{} holds a build with other options; use a new folder or the same options: {}",
                                  options_.out.string(), join_problems(differences)));
  }

  // OUT already holds this build, finished: report it instead of simulating again (the work folder is gone).
  std::optional<SumoBuildReport> finished_build(const std::map<std::string, std::string>& final_parameters) const {
    if (!fs::exists(options_.out / "manifest.json") || !fs::exists(options_.out / "mining.json")) return std::nullopt;
    const data::DatasetReader reader(options_.out);
    const data::DatasetBuildOptions& built = reader.manifest().build;
    if (built.parameters != final_parameters) return std::nullopt;  // DatasetWriter will refuse it with the details
    SumoBuildReport report;
    report.manifest = reader.manifest();
    report.units = built.unit_count;
    report.mining = read_mining_json(options_.out / "mining.json");
    report.already_built = true;
    return report;
  }

  std::string map_key(const SumoRun& plan) const {
    return fmt::format("{}-seed-{}.net.xml", names_[plan.scenario], plan.seed);
  }
  static std::string info_name(data::BuildUnit unit) { return fmt::format("unit-{:06}.json", unit.value()); }
  fs::path run_dir(const SumoRun& plan) const {
    return work_ / "runs" / names_[plan.scenario] / fmt::format("seed-{}", plan.seed);
  }

  // A unit is staged when its info file and a verifying shard exist (the info is written before the shard).
  std::optional<UnitInfo> staged_info(data::DatasetWriter& stage, const fs::path& stage_root,
                                      const SumoRun& plan) const {
    const fs::path path = stage_root / "unit-info" / info_name(plan.unit);
    if (!fs::exists(path) || !stage.has_unit(plan.unit)) return std::nullopt;
    try {
      const json j = json::parse(read_file(path));
      UnitInfo info{j.at("split").get<std::string>(), j.at("samples").get<std::uint64_t>(),
                    mining_from_json(j.at("mining"))};
      if (info.split != plan.split) return std::nullopt;
      return info;
    } catch (const json::exception&) {
      return std::nullopt;  // a damaged info file: build the unit again
    }
  }

  void build_cycle(data::DatasetWriter& stage, const std::vector<SumoRun>& pending, std::vector<UnitInfo>& infos,
                   SumoBuildReport& report, std::uint64_t train_before) {
    const auto sim_start = std::chrono::steady_clock::now();
    for (std::size_t s = 0; s < names_.size(); ++s) {
      sim::RunBatchOptions batch;
      batch.scenario = options_.scenarios[s];
      batch.duration_s = options_.duration_s;
      batch.jobs = options_.jobs;
      batch.quiet = options_.quiet;
      for (const SumoRun& plan : pending)
        if (plan.scenario == s) batch.seeds.push_back(plan.seed);
      if (batch.seeds.empty()) continue;
      if (progress_)
        progress_({fmt::format("simulate {} x {}", batch.seeds.size(), names_[s]), train_before, options_.train_samples,
                   report.samples_written});
      sim::run_batch(batch, work_ / "runs" / names_[s]);
    }
    const auto label_start = std::chrono::steady_clock::now();
    report.simulate_seconds += std::chrono::duration<double>(label_start - sim_start).count();

    std::mutex mutex;  // infos, report, progress
    std::uint64_t train_now = train_before;
    parallel_for(pending.size(), options_.threads, [&](std::size_t i) {
      const UnitInfo info = build_unit(stage, stage_dir(), pending[i], run_dir(pending[i]));
      std::lock_guard lock(mutex);
      infos[pending[i].unit.value()] = info;
      ++report.runs_labeled;
      report.samples_written += info.samples;
      if (info.split == "train") train_now += info.samples;
      if (progress_) progress_({"label", train_now, options_.train_samples, report.samples_written});
    });
    report.label_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - label_start).count();
  }

  UnitInfo build_unit(data::DatasetWriter& stage, const fs::path& stage_root, const SumoRun& plan,
                      const fs::path& dir) const {
    const sim::TruthRun run = sim::read_truth_run(dir);
    sim::NoiseParams noise = options_.noise;
    noise.driver = drivers_[plan.scenario];
    const data::Scene recording = run.recording(noise, run.noise_seed);
    const std::string scene_name = fmt::format("{}/seed-{}", names_[plan.scenario], plan.seed);
    stage.add_map(map_key(plan), without_generator_comment(read_file(dir / "map.net.xml")));
    // The run's traffic-light states beside its map (a run folder from before them has none).
    if (fs::exists(dir / "signals.csv")) stage.add_signals(map_key(plan), read_file(dir / "signals.csv"));

    std::unordered_map<std::string, const sim::VehicleTruthSteps*> truth_by_id;
    for (const sim::VehicleTruthSteps& v : run.vehicles) truth_by_id.emplace(v.id, &v);
    const pipeline::WindowSampler sampler(run.graph, recording, scene_name, map_key(plan), options_.sample);
    UnitInfo info;
    info.split = plan.split;
    info.mining.runs = 1;
    data::WindowCounts excluded;
    std::vector<data::Sample> samples;
    for (std::size_t target = 0; target < recording.tracks.size(); ++target) {
      const data::Track& track = recording.tracks[target];
      const auto truth_it = truth_by_id.find(track.id);
      if (truth_it == truth_by_id.end())
        throw InputError(fmt::format("{}: recorded vehicle {} has no truth", dir.string(), track.id));
      const sim::VehicleTruthSteps& truth = *truth_it->second;
      std::vector<double> truth_times;
      for (const data::TrackSample& s : truth.samples) truth_times.push_back(s.t_s);
      for (const double t0 : sampler.candidates(target)) {
        ++info.mining.windows;
        const pipeline::LabeledWindow window = sampler.label(target, t0);
        std::optional<std::string> reason = window.excluded;
        if (!reason && !truth.labelable) reason = fmt::format("no SUMO truth ({})", truth.reason);
        if (reason) {
          ++excluded[*reason];
          ++info.mining.excluded;
          continue;
        }
        ++info.mining.labelable;
        pipeline::add_labels(info.mining.labeler_all, window.future_labels);
        if (!options_.mining.keeps(window.has_maneuver, scene_name, track.id, t0)) {
          ++info.mining.mined_out;
          continue;
        }
        ++(window.has_maneuver ? info.mining.kept_maneuver : info.mining.kept_cruise);
        std::vector<data::Action> truth_labels =
            data::labels_on_grid(truth_times, truth.actions, data::future_grid(options_.sample.window, t0));
        pipeline::add_labels(info.mining.labeler_kept, window.future_labels);
        pipeline::add_labels(info.mining.truth_kept, truth_labels);
        samples.push_back(sampler.assemble(window, std::move(truth_labels)));
      }
    }
    info.samples = samples.size();
    json j = {{"unit", plan.unit.value()}, {"scenario", names_[plan.scenario]}, {"seed", plan.seed},
              {"split", plan.split},       {"samples", info.samples},           {"mining", to_json(info.mining)}};
    write_file_atomically(stage_root / "unit-info" / info_name(plan.unit), j.dump(2) + "\n");
    stage.write_unit(plan.unit, plan.split, samples, excluded);  // last: a staged shard means a complete unit
    if (!options_.keep_work) {
      std::error_code ec;
      fs::remove_all(dir, ec);
      fs::remove(dir.string() + ".log", ec);
    }
    return info;
  }

  // A hard link costs no space and is atomic; across file systems the shard is copied atomically instead.
  static void link_or_copy(const fs::path& from, const fs::path& to) {
    fs::create_directories(to.parent_path());
    std::error_code ec;
    fs::remove(to, ec);
    fs::create_hard_link(from, to, ec);
    if (ec) write_file_atomically(to, read_file(from));
  }

  const SumoBuildOptions options_;  // a copy: a build holds no reference to its caller's config
  const pipeline::BuildProgressCallback progress_;
  const SumoRunPlan plan_;
  std::vector<std::string> names_;
  std::vector<sim::DriverBehaviourParams> drivers_;  // per scenario: its driver_behaviour, off with the build's switch
  std::vector<std::string> fingerprints_;
  fs::path work_;
};

std::string percent(std::uint64_t part, std::uint64_t whole) {
  return whole == 0 ? "-" : fmt::format("{:.1f} %", 100.0 * static_cast<double>(part) / static_cast<double>(whole));
}

std::string share_row(const std::string& split, const std::string& what, std::uint64_t samples,
                      const pipeline::ActionCounts& counts) {
  std::uint64_t total = 0;
  for (const auto c : counts) total += c;
  std::string row = fmt::format("| {} | {} | {} |", split, what, samples);
  for (const auto c : counts) row += fmt::format(" {} |", percent(c, total));
  row += '\n';
  return row;
}

}  // namespace

SumoBuildReport build_sumo_dataset(const SumoBuildOptions& options, const pipeline::BuildProgressCallback& progress) {
  options.validate();
  const FolderLock lock(options.out);
  return Build(options, progress).run();
}

SumoUnitReport stage_sumo_unit(const SumoBuildOptions& options, data::BuildUnit unit) {
  options.validate();
  return Build(options, {}).stage_one(unit);
}

std::string units_of_rounds(const SumoBuildOptions& options, std::uint32_t rounds) {
  options.validate();
  return Build(options, {}).units_of_rounds(rounds);
}

SumoBuildReport build_sumo_dataset_in_locked_folder(const SumoBuildOptions& options,
                                                    const pipeline::BuildProgressCallback& progress) {
  options.validate();
  return Build(options, progress).run();
}

std::string format_mining_markdown(const std::map<std::string, MiningCounts>& mining) {
  std::string md =
      "## Mining rule\n\n"
      "A labelable window whose labels (all 5 s) contain a turn or a lane change is kept; a pure-cruise window is "
      "kept with a seeded probability (hash of seed, run, vehicle, t0). Mined-out windows are not counted as "
      "unlabelable.\n\n"
      "| split | runs | candidate windows | excluded | labelable | kept (maneuver) | kept (cruise) | mined out |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const auto& [split, c] : mining)
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", split, c.runs, c.windows, c.excluded, c.labelable,
                      c.kept_maneuver, c.kept_cruise, c.mined_out);
  md +=
      "\n### Label shares of the future steps, without and with mining\n\n"
      "| split | labels | windows | c | tl | tr | ll | lr |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& [split, c] : mining) {
    md += share_row(split, "labeler, all labelable windows (no mining)", c.labelable, c.labeler_all);
    md += share_row(split, "labeler, samples (mined)", c.kept_maneuver + c.kept_cruise, c.labeler_kept);
    md += share_row(split, "SUMO truth, samples (mined)", c.kept_maneuver + c.kept_cruise, c.truth_kept);
  }
  return md;
}

std::map<std::string, MiningCounts> read_mining_json(const fs::path& path) {
  std::map<std::string, MiningCounts> out;
  try {
    const json j = json::parse(read_file(path));
    for (const auto& [split, counts] : j.items()) out[split] = mining_from_json(counts);
  } catch (const json::exception& e) {
    throw InputError(path.string(), std::nullopt, e.what());
  }
  return out;
}

}  // namespace actseq::studies
