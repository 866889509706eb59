#include "actseq/studies/labeler_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <unordered_map>

#include "actseq/core/error.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/eval/report.hpp"
#include "actseq/sim/noise_json.hpp"

namespace actseq::studies {

using data::Action;

void LabelerCheckOptions::validate() const {
  validate_thread_count(threads, "labeling threads");  // before the simulations, not after minutes of them
  if (noise_levels_m.empty()) throw ConfigError("no noise levels given");
  for (double s : noise_levels_m)
    if (!(s >= 0 && std::isfinite(s))) throw ConfigError(fmt::format("noise level {} is not a sigma >= 0", s));
  reference_noise.validate();
  window.validate();
  labeler.validate();
}

sim::NoiseParams noise_at_level(const sim::NoiseParams& reference, double sigma_m) {
  sim::NoiseParams p = reference;
  const double scale = reference.position_sigma_m > 0 ? sigma_m / reference.position_sigma_m : 0.0;
  p.position_sigma_m = sigma_m;
  p.bias_sigma_m = reference.bias_sigma_m * scale;
  if (sigma_m == 0) p.drop_probability = 0;  // level 0 is the clean recording
  return p;
}

namespace {

struct VehicleResult {
  eval::StepScores window_steps, track_steps;
  eval::UnitCounts windows, tracks;
  eval::BoundaryErrors boundaries;
  eval::WindowErrorAnatomy anatomy;
  std::vector<FailureExample> failures;
};

// The labeler's labels of a unit scored against its truth: a refused unit rejects every truth step.
void score(const std::vector<Action>& truth, const labeler::TrackLabels& labels, eval::StepScores& scores) {
  if (!labels.labelable) {
    scores.add_rejected(truth);
    return;
  }
  std::vector<std::optional<Action>> predicted;
  predicted.reserve(labels.steps.size());
  for (const auto& step : labels.steps) predicted.push_back(step.action);
  scores.add(truth, predicted);
}

VehicleResult evaluate_vehicle(const sim::TruthRun& run, const sim::VehicleTruthSteps& truth,
                               const data::Track* recorded, const LabelerCheckOptions& options) {
  VehicleResult r;
  r.tracks.candidates = 1;
  if (!recorded) {  // every sample dropped
    ++r.tracks.skipped;
    ++r.tracks.skipped_reasons["no samples recorded"];
    return r;
  }
  // Only a labelable truth has actions to look up.
  const std::optional<eval::TruthTimeline> timeline =
      truth.labelable ? std::optional<eval::TruthTimeline>(std::in_place, truth.id, truth.samples, truth.actions)
                      : std::nullopt;

  // Whole track.
  if (!truth.labelable) {
    ++r.tracks.truth_unlabelable;
  } else {
    const labeler::TrackLabels labels = labeler::label_track(run.graph, *recorded, options.labeler);
    const std::vector<Action> t = timeline->actions_at(recorded->samples);
    ++r.tracks.truth_labelable;
    score(t, labels, r.track_steps);
    if (!labels.labelable) {
      ++r.tracks.rejected;
      ++r.tracks.rejected_reasons[std::string(labeler::to_string(*labels.reason))];
    } else if (labels.ordered == data::ordered_sequence(t)) {
      ++r.tracks.ordered_exact;
    }
  }

  // 5 s windows, each labeled on its own.
  for (double t0 : data::candidate_t0s(*recorded, options.window)) {
    ++r.windows.candidates;
    if (const auto skip = data::check_target_window(*recorded, t0, options.window)) {
      ++r.windows.skipped;
      ++r.windows.skipped_reasons[data::skip_reason(*skip, options.window)];
      continue;
    }
    if (!truth.labelable) {
      ++r.windows.truth_unlabelable;
      continue;
    }
    const auto samples = data::window_samples(*recorded, t0, options.window);
    data::Track window{recorded->id, data::ObjectType::others, {samples.begin(), samples.end()}};
    const labeler::TrackLabels labels = labeler::label_track(run.graph, window, options.labeler);
    std::vector<Action> t = timeline->actions_at(window.samples);
    ++r.windows.truth_labelable;
    score(t, labels, r.window_steps);
    std::string failure;
    if (!labels.labelable) {
      ++r.windows.rejected;
      ++r.windows.rejected_reasons[std::string(labeler::to_string(*labels.reason))];
      failure = "rejected";
    } else if (!labeler::every_step_labelled(labels)) {  // cut at the map's edge: its ordered sequence is a part's
      ++r.windows.rejected;
      ++r.windows.rejected_reasons["off the map (cut)"];
      failure = "rejected";
    } else {
      const bool exact = labels.ordered == data::ordered_sequence(t);
      if (exact)
        ++r.windows.ordered_exact;
      else
        failure = "sequence";
      std::vector<Action> predicted;
      std::vector<double> times;
      for (std::size_t i = 0; i < labels.steps.size(); ++i) {
        predicted.push_back(*labels.steps[i].action);
        times.push_back(window.samples[i].t_s);
      }
      eval::add_boundary_errors(t, predicted, Action::change_left, r.boundaries, times);
      eval::add_boundary_errors(t, predicted, Action::change_right, r.boundaries, times);
      r.anatomy.add(t, predicted, exact);
    }
    if (!failure.empty() && r.failures.size() < 2)  // a few per vehicle; the report keeps a spread
      r.failures.push_back({failure, run.dir.filename().string(), std::move(window), labels, std::move(t)});
  }
  return r;
}

std::uint64_t level_seed(std::uint64_t noise_seed, double sigma_m) {
  // A distinct, reproducible noise stream per level (FNV-style mix of the level in millimetres).
  std::uint64_t h = noise_seed ^ 0x9e3779b97f4a7c15ULL;
  h ^= static_cast<std::uint64_t>(std::llround(sigma_m * 1000)) + 0x100000001b3ULL + (h << 6) + (h >> 2);
  return h;
}

}  // namespace

LabelerCheckReport check_labeler(const std::vector<sim::TruthRun>& runs, const LabelerCheckOptions& options,
                                 const CheckProgress& progress) {
  options.validate();
  LabelerCheckReport report;
  for (const auto& run : runs) {
    if (report.scenario.empty()) report.scenario = run.scenario_name;
    report.seeds.push_back(run.seed);
    report.vehicles += run.vehicles.size();
  }
  // Driver behaviour belongs to the drivers, not the detector: one realistic path per run, noised per level.
  std::vector<data::Scene> driven;
  driven.reserve(runs.size());
  for (const auto& run : runs)
    driven.push_back(sim::apply_driver_behaviour(run.noise_free_scene(), run.truth_lanes(), run.graph,
                                                 options.reference_noise.driver, run.noise_seed));

  for (double sigma : options.noise_levels_m) {
    NoiseLevelReport level;
    level.sigma_m = sigma;
    level.noise = noise_at_level(options.reference_noise, sigma);
    // Work items: (run, vehicle), in order; results merged in that order whatever thread ran them.
    std::vector<data::Scene> recordings;
    std::vector<std::pair<std::size_t, std::size_t>> items;
    std::vector<std::vector<const data::Track*>> recorded(runs.size());
    for (std::size_t r = 0; r < runs.size(); ++r) {
      recordings.push_back(sim::apply_noise(driven[r], level.noise, level_seed(runs[r].noise_seed, sigma)));
    }
    for (std::size_t r = 0; r < runs.size(); ++r) {
      std::unordered_map<std::string, const data::Track*> by_id;
      for (const auto& t : recordings[r].tracks) by_id.emplace(t.id, &t);
      for (std::size_t v = 0; v < runs[r].vehicles.size(); ++v) {
        const auto it = by_id.find(runs[r].vehicles[v].id);
        recorded[r].push_back(it == by_id.end() ? nullptr : it->second);
        items.emplace_back(r, v);
      }
    }
    const std::vector<VehicleResult> results =
        parallel_transform<VehicleResult>(items.size(), options.threads, [&](std::size_t i) {
          const auto [r, v] = items[i];
          return evaluate_vehicle(runs[r], runs[r].vehicles[v], recorded[r][v], options);
        });

    // Failure examples: round robin over vehicles so they are not all from one car.
    for (std::size_t round = 0; round < 2 && level.failures.size() < options.failure_examples; ++round)
      for (std::size_t i = 0; i < results.size() && level.failures.size() < options.failure_examples; i += 7)
        if (round < results[i].failures.size()) level.failures.push_back(results[i].failures[round]);
    for (auto& r : results) {
      level.window_steps.merge(r.window_steps);
      level.track_steps.merge(r.track_steps);
      level.windows.merge(r.windows);
      level.tracks.merge(r.tracks);
      level.lane_change_boundaries_s.merge(r.boundaries);
      level.anatomy.merge(r.anatomy);
    }
    if (progress)
      progress(fmt::format("noise {:.2f} m: {} windows ({} truth-labelable), per-step accuracy {:.4f}", sigma,
                           level.windows.candidates, level.windows.truth_labelable, level.window_steps.accuracy()));
    report.levels.push_back(std::move(level));
  }
  return report;
}

namespace {

nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json per_class(const eval::StepScores& s, std::optional<double> (eval::StepScores::*metric)(Action) const) {
  nlohmann::json out = nlohmann::json::object();
  for (Action a : data::all_actions) out[std::string(data::to_code(a))] = optional_number((s.*metric)(a));
  return out;
}

std::vector<double> absolute(std::vector<double> v) {
  for (auto& x : v) x = std::abs(x);
  return v;
}

nlohmann::json boundary_json(const std::vector<double>& errors) {
  const auto abs_errors = absolute(errors);
  return {{"count", errors.size()},
          {"median", optional_number(eval::quantile(abs_errors, 0.5))},
          {"p90", optional_number(eval::quantile(abs_errors, 0.9))},
          {"mean_signed", errors.empty() ? nlohmann::json(nullptr)
                                         : nlohmann::json(std::accumulate(errors.begin(), errors.end(), 0.0) /
                                                          static_cast<double>(errors.size()))}};
}

double fraction(std::uint64_t a, std::uint64_t b) { return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0; }

nlohmann::json units_json(const eval::UnitCounts& u) {
  return {{"candidates", u.candidates},           {"skipped", u.skipped},
          {"skipped_reasons", u.skipped_reasons}, {"truth_unlabelable", u.truth_unlabelable},
          {"truth_labelable", u.truth_labelable}, {"rejected", u.rejected},
          {"ordered_exact", u.ordered_exact}};
}

nlohmann::json scores_json(const eval::StepScores& s, const eval::UnitCounts& u) {
  return {{"per_step_accuracy", s.accuracy()},
          {"steps", s.truth_steps()},
          {"precision", per_class(s, &eval::StepScores::precision)},
          {"recall", per_class(s, &eval::StepScores::recall)},
          {"f1", per_class(s, &eval::StepScores::f1)},
          {"ordered_exact_match", u.ordered_exact_fraction()},
          {"unlabelable", {{"fraction", u.rejected_fraction()}, {"reasons", u.rejected_reasons}}},
          {"counts", units_json(u)}};
}

std::string median_abs(const std::vector<double>& errors) {
  const auto m = eval::quantile(absolute(errors), 0.5);
  return m ? fmt::format("{:.2f}", *m) : "-";
}

std::string pct(std::optional<double> v) { return v ? fmt::format("{:.1f}", 100 * *v) : "-"; }

}  // namespace

nlohmann::json to_json(const LabelerCheckReport& report, const LabelerCheckOptions& options) {
  nlohmann::json levels = nlohmann::json::array();
  for (const auto& l : report.levels) {
    nlohmann::json j = scores_json(l.window_steps, l.windows);  // windows are the primary unit (as Argoverse)
    j["noise"] =
        sim::to_json(l.noise, sim::DriverInNoiseJson::enabled_only);  // scenarios/README.md, "Driver behaviour"
    j["boundary_error_s"] = {{"start", boundary_json(l.lane_change_boundaries_s.start)},
                             {"end", boundary_json(l.lane_change_boundaries_s.end)},
                             {"lane_changes_matched", l.lane_change_boundaries_s.matched},
                             {"lane_changes_missed", l.lane_change_boundaries_s.missed}};
    const auto& a = l.anatomy;
    j["error_anatomy"] = {{"lane_change_steps", a.lane_change_steps},
                          {"missed_in_changes_cut_at_start", a.missed_in_changes_cut_at_start},
                          {"missed_in_changes_cut_at_end", a.missed_in_changes_cut_at_end},
                          {"missed_in_complete_changes", a.missed_in_complete_changes},
                          {"extra_lane_change_steps", a.extra_lane_change_steps},
                          {"ordered_failures", a.ordered_failures},
                          {"ordered_failures_with_cut_maneuver", a.ordered_failures_with_cut_maneuver}};
    j["whole_tracks"] = scores_json(l.track_steps, l.tracks);
    levels.push_back({{"sigma_m", l.sigma_m}, {"windows", j}});
  }
  return {{"scenario", report.scenario},
          {"seeds", report.seeds},
          {"vehicles", report.vehicles},
          {"window",
           {{"observed_steps", options.window.observed_steps},
            {"future_steps", options.window.future_steps},
            {"stride_steps", options.window.stride_steps},
            {"max_gap_s", options.window.max_gap_s}}},
          {"labeler", labeler::to_json(options.labeler)},
          {"levels", levels}};
}

std::string to_markdown(const LabelerCheckReport& report, const LabelerCheckOptions& options) {
  std::string seeds;
  for (auto s : report.seeds) seeds += (seeds.empty() ? "" : ",") + std::to_string(s);
  std::string md = fmt::format(
      "# Labeler vs SUMO truth: {}\n\nSeeds {}; {} vehicles; 5 s windows every {} steps, each "
      "labeled on its own; driver behaviour (wander, corner cutting, cut tracks) {}. All scores in %.\n\n",
      report.scenario, seeds, report.vehicles, options.window.stride_steps,
      options.reference_noise.driver.enabled ? "on" : "off");
  std::vector<std::vector<std::string>> rows;
  for (const auto& l : report.levels) {
    const auto& s = l.window_steps;
    const auto& u = l.windows;
    rows.push_back({fmt::format("{:.1f}", l.sigma_m), std::to_string(u.truth_labelable), pct(s.accuracy()),
                    pct(s.f1(Action::cruise)), pct(s.f1(Action::turn_left)), pct(s.f1(Action::turn_right)),
                    pct(s.f1(Action::change_left)), pct(s.f1(Action::change_right)), pct(u.ordered_exact_fraction()),
                    pct(u.rejected_fraction()),
                    median_abs(l.lane_change_boundaries_s.start) + " / " + median_abs(l.lane_change_boundaries_s.end)});
  }
  md += "## 5 s windows\n\n";
  md += eval::markdown_table({"noise m", "windows", "step acc", "F1 c", "F1 tl", "F1 tr", "F1 ll", "F1 lr",
                              "ordered exact", "rejected", "LC start/end median |err| s"},
                             rows);
  rows.clear();
  for (const auto& l : report.levels) {
    const auto& s = l.track_steps;
    const auto& u = l.tracks;
    rows.push_back({fmt::format("{:.1f}", l.sigma_m), std::to_string(u.truth_labelable), pct(s.accuracy()),
                    pct(s.f1(Action::turn_left)), pct(s.f1(Action::turn_right)), pct(s.f1(Action::change_left)),
                    pct(s.f1(Action::change_right)), pct(u.ordered_exact_fraction()), pct(u.rejected_fraction())});
  }
  md += "\n## Whole tracks\n\n";
  md += eval::markdown_table(
      {"noise m", "tracks", "step acc", "F1 tl", "F1 tr", "F1 ll", "F1 lr", "ordered exact", "rejected"}, rows);
  rows.clear();
  for (const auto& l : report.levels) {
    const auto& a = l.anatomy;
    rows.push_back({fmt::format("{:.1f}", l.sigma_m), std::to_string(a.lane_change_steps),
                    pct(fraction(a.missed_in_changes_cut_at_start, a.lane_change_steps)),
                    pct(fraction(a.missed_in_changes_cut_at_end, a.lane_change_steps)),
                    pct(fraction(a.missed_in_complete_changes, a.lane_change_steps)),
                    pct(fraction(a.extra_lane_change_steps, a.lane_change_steps)), std::to_string(a.ordered_failures),
                    pct(fraction(a.ordered_failures_with_cut_maneuver, a.ordered_failures))});
  }
  md += "\n## Where the window errors are\n\n";
  md +=
      "Lane-change steps the labeler missed, in changes already under way at the window's first step, still under "
      "way at its last step, and in complete changes, and extra lane-change steps (all as % of truth lane-change "
      "steps); ordered-sequence failures and "
      "the share of them with a truth maneuver cut by the window.\n\n";
  md += eval::markdown_table({"noise m", "LC steps", "missed, cut at start", "missed, cut at end", "missed, complete",
                              "extra", "ordered failures", "with a cut maneuver"},
                             rows);
  md += "\n## Why windows were rejected or skipped\n\n";
  for (const auto& l : report.levels) {
    md += fmt::format("- noise {:.1f} m: rejected", l.sigma_m);
    if (l.windows.rejected_reasons.empty()) md += " none";
    for (const auto& [k, v] : l.windows.rejected_reasons) md += fmt::format(" {} x{};", k, v);
    md += fmt::format(" skipped (not measured) {}", l.windows.skipped);
    for (const auto& [k, v] : l.windows.skipped_reasons) md += fmt::format(" [{} x{}]", k, v);
    md += fmt::format("; truth not labelable {}\n", l.windows.truth_unlabelable);
  }
  return md;
}

}  // namespace actseq::studies
