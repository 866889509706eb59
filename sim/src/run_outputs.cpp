// Run output folder: noisy tracks, noise-free truth, per-vehicle summary, network copy and manifest, all atomic.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/sim/noise_json.hpp"
#include "actseq/sim/run.hpp"

namespace actseq::sim {

namespace {

std::string action_text(const VehicleTruth& vehicle, const TruthSample& sample) {
  if (!vehicle.labelable() || !sample.action) return "";
  return std::string(data::to_code(*sample.action));
}

}  // namespace

std::string format_truth_csv(const GroundTruth& truth) {
  std::string out = "TRACK_ID,TIMESTAMP,X,Y,LANE_ID,ACTION\n";
  out.reserve(out.size() + truth.sample_count() * 48);
  for (const VehicleTruth& vehicle : truth.vehicles) {
    for (const TruthSample& s : vehicle.samples) {
      // Timestamps shortest round-trip (as tracks.csv), positions to the millimetre.
      fmt::format_to(std::back_inserter(out), "{},{},{:.3f},{:.3f},{},{}\n", vehicle.id, s.t_s, s.centre_m.x(),
                     s.centre_m.y(), truth.lane_id(s), action_text(vehicle, s));
    }
  }
  return out;
}

std::string format_vehicles_csv(const GroundTruth& truth) {
  std::string out = "TRACK_ID,TYPE,VCLASS,LENGTH,SAMPLES,LABELABLE,REASON,SEQUENCE\n";
  for (const VehicleTruth& v : truth.vehicles) {
    const std::string sequence = v.labelable() ? data::format_sequence(data::ordered_sequence(v.actions())) : "";
    // The sequence holds commas: quote it (RFC 4180).
    fmt::format_to(std::back_inserter(out), "{},{},{},{:.2f},{},{},{},\"{}\"\n", v.id, v.info.type_id, v.info.vclass,
                   v.info.length_m, v.samples.size(), v.labelable() ? 1 : 0,
                   v.not_labelable ? to_string(*v.not_labelable) : "", sequence);
  }
  return out;
}

std::string network_hash(const std::filesystem::path& net_file) {
  const std::string text = read_file(net_file);
  const std::size_t start = text.find("<net ");
  if (start == std::string::npos)
    throw InputError(net_file.string(), std::nullopt, "not a SUMO network (no <net> element)");
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a 64
  for (std::size_t i = start; i < text.size(); ++i) h = (h ^ static_cast<unsigned char>(text[i])) * 0x100000001b3ULL;
  return fmt::format("{:016x}", h);
}

std::string format_manifest(const SimulationRun& run) {
  using json = nlohmann::ordered_json;  // keys in the order written below, not alphabetical
  const GroundTruth& truth = run.truth;
  json not_labelable = json::object();
  const auto reasons = truth.not_labelable_counts();
  std::size_t not_labelable_total = 0;
  for (std::size_t r = 0; r < not_labelable_reason_count; ++r) {
    not_labelable[std::string(to_string(static_cast<NotLabelableReason>(r)))] = reasons[r];
    not_labelable_total += reasons[r];
  }
  json action_steps = json::object();
  const auto actions = truth.action_step_counts();
  for (const data::Action a : data::all_actions)
    action_steps[std::string(data::to_code(a))] = actions[static_cast<std::size_t>(a)];
  std::size_t lane_changes = 0;
  std::size_t turns = 0;
  for (const VehicleTruth& v : truth.vehicles) {
    if (!v.labelable()) continue;
    for (const data::Action a : data::ordered_sequence(v.actions())) {
      lane_changes += data::is_lane_change(a);
      turns += a == data::Action::turn_left || a == data::Action::turn_right;
    }
  }

  json manifest = {
      {"scenario", run.scenario_name},
      {"scenario_file", run.scenario_file.string()},
      {"seed", run.draws.seed},
      {"derived_seeds",
       {{"sumo", run.draws.sumo_seed},
        {"network", run.draws.network_seed},
        {"random_trips", run.draws.trips_seed},
        {"noise", run.draws.noise_seed}}},
      {"engine", run.engine_version},
      {"network_file", "map.net.xml"},
      {"network_hash_fnv1a64", network_hash(run.net_file)},
      {"network_rotation_deg", run.draws.rotate_deg},
      {"lane_change_duration_s", run.draws.lane_change_duration_s},
      {"duration_s", run.duration_s},
      {"step_s", truth.step_length_s},
      {"steps", truth.steps},
      {"vehicles", truth.vehicles.size()},
      {"vehicles_labelable", truth.vehicles.size() - not_labelable_total},
      {"not_labelable", not_labelable},
      {"truth_samples", truth.sample_count()},
      {"action_steps", action_steps},
      {"lane_changes", lane_changes},
      {"turns", turns},
      {"teleports", run.teleports},
      {"arrivals", run.arrivals},
      {"noise", to_json(run.noise, DriverInNoiseJson::parameters)},
      {"recording",
       {{"file", "tracks.csv"},
        {"tracks", run.recording.tracks.size()},
        {"samples", run.noise_report.samples_in - run.noise_report.samples_dropped},
        {"samples_dropped", run.noise_report.samples_dropped},
        {"samples_cut", run.noise_report.driver.samples_cut},
        {"tracks_cut_at_start", run.noise_report.driver.tracks_cut_at_start},
        {"tracks_cut_at_end", run.noise_report.driver.tracks_cut_at_end},
        {"tracks_lost", run.noise_report.tracks_lost}}},
      {"files", {"tracks.csv", "truth.csv", "vehicles.csv", "map.net.xml", "manifest.json"}},
  };
  // Only generated layouts: the manifests of the other network kinds stay as they were.
  if (!run.layout_json.empty()) manifest["layout"] = json::parse(run.layout_json);
  return manifest.dump(2) + "\n";
}

void write_run(const SimulationRun& run, const std::filesystem::path& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw IoError(fmt::format("cannot create output folder {}: {}", out_dir.string(), ec.message()));
  write_file_atomically(out_dir / "map.net.xml", read_file(run.net_file));
  data::write_argoverse_csv(run.recording, out_dir / "tracks.csv");
  write_file_atomically(out_dir / "truth.csv", format_truth_csv(run.truth));
  write_file_atomically(out_dir / "vehicles.csv", format_vehicles_csv(run.truth));
  write_file_atomically(out_dir / "signals.csv", data::format_signal_record(run.signals));
  // Last: a manifest means the folder is complete.
  write_file_atomically(out_dir / "manifest.json", format_manifest(run));
}

}  // namespace actseq::sim
