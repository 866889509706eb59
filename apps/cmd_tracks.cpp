// actseq tracks info: what an Argoverse forecasting CSV holds (tracks, durations, sampling rate, gaps, city).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "actseq/data/argoverse_csv.hpp"
#include "actseq/data/tracks_summary.hpp"
#include "commands.hpp"

namespace actseq::cli {

namespace {

// Argoverse timestamps have microsecond resolution; differences of 3e8-second doubles carry ~1e-8 s of noise.
double microseconds(double seconds) { return std::round(seconds * 1e6) / 1e6; }

void print_text(const data::Scene& scene, const data::TracksSummary& s) {
  using data::ObjectType;
  const auto count = [&](ObjectType type) { return s.per_type[static_cast<std::size_t>(type)]; };
  fmt::print("file:          {}\n", scene.source);
  fmt::print("city:          {}\n", s.city);
  fmt::print("tracks:        {} (AGENT {}, AV {}, OTHERS {})\n", s.tracks, count(ObjectType::agent),
             count(ObjectType::av), count(ObjectType::others));
  fmt::print("samples:       {}\n", s.samples);
  fmt::print("scene span:    {:.3f} s ({:.6f} .. {:.6f})\n", s.last_t_s - s.first_t_s, s.first_t_s, s.last_t_s);
  fmt::print("durations:     min {:.2f} s, mean {:.2f} s, max {:.2f} s\n", s.duration_min_s, s.duration_mean_s,
             s.duration_max_s);
  if (s.focal_id)
    fmt::print("focal (AGENT): {}, {} samples, {:.2f} s\n", *s.focal_id, s.focal_samples, s.focal_duration_s);
  else
    fmt::print("focal (AGENT): none\n");
  if (!s.median_dt_s) {
    fmt::print("sampling:      n/a (no track has two samples)\n");
    return;
  }
  fmt::print("sampling:      median step {:.3f} s ({:.1f} Hz)\n", *s.median_dt_s, 1.0 / *s.median_dt_s);
  if (s.largest_gap) {
    fmt::print("gaps:          {} step{} over {:.3f} s; largest {:.3f} s on track {} after t = {:.6f}\n", s.gap_count,
               s.gap_count == 1 ? "" : "s", data::kGapFactor * *s.median_dt_s, s.largest_gap->dt_s,
               s.largest_gap->track_id, s.largest_gap->after_t_s);
  } else {
    fmt::print("gaps:          none (no step over {:.3f} s)\n", data::kGapFactor * *s.median_dt_s);
  }
}

nlohmann::json to_json(const data::Scene& scene, const data::TracksSummary& s) {
  using data::ObjectType;
  const auto count = [&](ObjectType type) { return s.per_type[static_cast<std::size_t>(type)]; };
  const auto optional_number = [](const std::optional<double>& value, double (*transform)(double)) {
    return value ? nlohmann::json(transform(*value)) : nlohmann::json();
  };
  nlohmann::json out = {
      {"file", scene.source},
      {"city", s.city},
      {"tracks", s.tracks},
      {"samples", s.samples},
      {"object_types",
       {{"AGENT", count(ObjectType::agent)}, {"AV", count(ObjectType::av)}, {"OTHERS", count(ObjectType::others)}}},
      {"duration_s",
       {{"min", microseconds(s.duration_min_s)},
        {"mean", microseconds(s.duration_mean_s)},
        {"max", microseconds(s.duration_max_s)}}},
      {"scene_span_s", microseconds(s.last_t_s - s.first_t_s)},
      {"first_timestamp", s.first_t_s},
      {"last_timestamp", s.last_t_s},
      {"focal_track", s.focal_id ? nlohmann::json(*s.focal_id) : nlohmann::json()},
      {"median_dt_s", optional_number(s.median_dt_s, microseconds)},
      {"sampling_hz",
       optional_number(s.median_dt_s, [](double dt) { return std::round(1e3 / microseconds(dt)) / 1e3; })},
  };
  nlohmann::json gaps = {{"count", s.gap_count}};
  if (s.median_dt_s) gaps["threshold_s"] = microseconds(data::kGapFactor * *s.median_dt_s);
  if (s.largest_gap) {
    gaps["largest_s"] = microseconds(s.largest_gap->dt_s);
    gaps["largest_track"] = s.largest_gap->track_id;
    gaps["largest_after_timestamp"] = s.largest_gap->after_t_s;
  }
  out["gaps"] = gaps;
  return out;
}

struct InfoOptions {
  std::string csv_path;
  bool json = false;
};

void run_info(const InfoOptions& options) {
  const data::Scene scene = data::read_argoverse_csv(options.csv_path);
  const data::TracksSummary summary = data::summarize_tracks(scene);
  if (options.json)
    std::cout << to_json(scene, summary).dump(2) << "\n";
  else
    print_text(scene, summary);
}

}  // namespace

void register_tracks_commands(CLI::App& tracks_group) {
  CLI::App* group = &tracks_group;
  group->require_subcommand(1);

  auto info = std::make_shared<InfoOptions>();
  CLI::App* info_cmd = group->add_subcommand(
      "info",
      "Summarise an Argoverse forecasting CSV: tracks per object type, track durations and scene\n"
      "span, sampling rate (median step), gaps (steps over 1.5x the median) and city.\n"
      "The file is read strictly: any malformed row is an error naming its line.");
  info_cmd
      ->add_option("CSV", info->csv_path,
                   "Argoverse 1 forecasting CSV (TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,"
                   "CITY_NAME)")
      ->required();
  info_cmd->add_flag("--json", info->json, "Print one JSON object instead of text");
  info_cmd->footer("Example:\n  actseq tracks info forecasting/train/data/1234.csv --json");
  info_cmd->callback([info] { run_info(*info); });
}

}  // namespace actseq::cli
