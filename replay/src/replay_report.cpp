// predictions.csv, metrics.json and report.md of a replay (atomic files; the folder is staged by run_replay).
#include "replay_report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/eval/prediction_report.hpp"
#include "actseq/pipeline/prediction_eval.hpp"
#include "actseq/predictor/ordered_sequences.hpp"
#include "actseq/render/line_chart.hpp"

namespace actseq::replay {

namespace {

using nlohmann::json;

json optional_number(std::optional<double> v) { return v ? json(*v) : json(nullptr); }

json truth_json(const ReplayTruthScores& s) {
  json out = {{"predictions", s.predictions},
              {"without_truth", s.without_truth},
              {"past_end", s.past_end},
              {"missing_steps", s.missing_steps},
              {"full_future", s.full_future}};
  out.update(pipeline::step_metrics_json(s.steps));
  out.update(pipeline::sequence_metrics_json(s.sequences));
  json bands = json::object();
  for (std::size_t b = 0; b < kLeadBands.size(); ++b)
    bands[kLeadBands[b].name] = pipeline::step_metrics_json(s.by_lead[b]);
  out["by_lead"] = bands;
  return out;
}

json anticipation_json(const AnticipationSummary& a) {
  return {{"events", a.events},
          {"observed", a.observed},
          {"anticipated", a.anticipated},
          {"never_anticipated", a.never()},
          {"median_anticipation_s", optional_number(a.median_s)}};
}

// The real-time factor of the rounds with about as many predictions (the loop's cost grows with them).
struct LoadBand {
  std::size_t min_predictions = 0;
  std::size_t max_predictions = 0;  // inclusive
  std::size_t rounds = 0;
  double predictions = 0;  // mean per round
  double real_time_factor = 0;
  double prediction_share = 0;
};

std::vector<LoadBand> load_bands(const ReplayRecord& record, double every_s) {
  std::vector<LoadBand> bands = {{0, 9}, {10, 29}, {30, 49}, {50, 69}, {70, 1000000}};
  for (LoadBand& b : bands) {
    double wall = 0;
    double prediction = 0;
    std::size_t predictions = 0;
    for (const RoundTiming& r : record.round_timings) {
      if (r.predictions < b.min_predictions || r.predictions > b.max_predictions) continue;
      ++b.rounds;
      wall += r.loop_wall_s;
      prediction += r.prediction_wall_s;
      predictions += r.predictions;
    }
    if (b.rounds == 0) continue;
    b.predictions = static_cast<double>(predictions) / static_cast<double>(b.rounds);
    b.real_time_factor = wall > 0 ? static_cast<double>(b.rounds) * every_s / wall : 0;
    b.prediction_share = wall > 0 ? prediction / wall : 0;
  }
  std::erase_if(bands, [](const LoadBand& b) { return b.rounds == 0; });
  return bands;
}

const char* smoothing_name(labeler::SmoothingMode mode) {
  return mode == labeler::SmoothingMode::causal ? "forward" : "window";
}

std::string percent(std::optional<double> v) { return v ? fmt::format("{:.1f}", 100 * *v) : std::string("-"); }

std::string seconds(std::optional<double> v) { return v ? fmt::format("{:.1f} s", *v) : std::string("-"); }

std::string anticipation_row(const char* name, const AnticipationSummary& a) {
  return fmt::format("| {} | {} | {} | {} | {} | {} |\n", name, a.events, a.observed, a.anticipated, a.never(),
                     seconds(a.median_s));
}

// The command line's predictor options: --model for the network (as before the other predictors existed).
std::string predictor_options(const ReplayOptions& o) {
  switch (o.predictor.kind) {
    case PredictorKind::network:
      return "--model " + o.model.string();
    case PredictorKind::knn:
      return fmt::format("--predictor knn --knn-data {} --knn-k {}", o.predictor.knn_data.string(), o.predictor.knn.k);
    case PredictorKind::map_heuristic:
    case PredictorKind::cruise:
      break;
  }
  return std::string("--predictor ") + predictor_kind_name(o.predictor.kind);
}

json alarm_json(const AlarmScore& a) {
  json out = {{"threshold", a.on},
              {"events", a.events},
              {"detected", a.detected},
              {"missed", a.missed()},
              {"median_lead_s", optional_number(a.median_lead_s)},
              {"mean_lead_s", optional_number(a.mean_lead_s)},
              {"alarms", a.alarms},
              {"false_alarms", a.false_alarms},
              {"false_alarms_per_vehicle_hour", a.false_alarms_per_vehicle_hour},
              {"toggles_per_vehicle_s", a.toggles_per_vehicle_s}};
  if (a.off) out["off"] = *a.off;
  return out;
}

json open_loop_json(const OpenLoopScores& o) {
  json classes = json::object();
  for (const ClassOpenLoop& c : o.classes) {
    json sweep = json::array();
    for (const AlarmScore& a : c.sweep) sweep.push_back(alarm_json(a));
    classes[std::string(data::to_code(c.action))] = {{"sweep", sweep},
                                                     {"at_on", alarm_json(c.at_on)},
                                                     {"at_off", alarm_json(c.at_off)},
                                                     {"hysteresis", alarm_json(c.hysteresis)}};
  }
  return {{"scored_predictions", o.predictions},
          {"runs", o.runs},
          {"vehicle_s", o.vehicle_s},
          {"period_s", o.period_s},
          {"flicker", {{"most_likely_changes", o.most_likely_changes}, {"per_vehicle_s", o.flicker_per_vehicle_s}}},
          {"hysteresis", {{"on", o.hysteresis.on}, {"off", o.hysteresis.off}}},
          {"classes", classes},
          {"definitions", "actseq/replay/open_loop.hpp"}};
}

std::string lead(const AlarmScore& a) {
  return a.median_lead_s ? fmt::format("{:.2f} s", *a.median_lead_s) : std::string("-");
}

std::string alarm_row(const std::string& rule, const AlarmScore& a) {
  return fmt::format("| {} | {} | {} | {} | {} | {} | {:.1f} | {:.3f} |\n", rule, a.events, a.detected, lead(a),
                     a.alarms, a.false_alarms, a.false_alarms_per_vehicle_hour, a.toggles_per_vehicle_s);
}

std::string open_loop_markdown(const OpenLoopScores& o) {
  std::string md = fmt::format(
      "\n## Open loop: lead time, false alarms, flicker (SUMO truth)\n\n{} predictions of vehicles with truth in {} "
      "runs ({:.0f} vehicle-s at one prediction per {} s). Alarm of a class: its largest probability over the 3 s "
      "horizon at or above the threshold; an event: a true start of the class with a prediction in the 3 s before "
      "it; lead: start minus the earliest alarmed prediction in those 3 s; a false alarm: an episode of consecutive "
      "alarmed predictions none of whose 3 s truth holds the class (definitions: open_loop.hpp).\n\n"
      "Flicker of the most likely action (first maneuver of the top-1 sequence): {} changes, **{:.3f} per "
      "vehicle-second**.\n\n",
      o.predictions, o.runs, o.vehicle_s, o.period_s, o.most_likely_changes, o.flicker_per_vehicle_s);
  md += fmt::format(
      "Hysteresis filter (causal: on at p >= {}, off below {}) against the plain thresholds at its two ends; its "
      "lead-time cost is its lead against the plain {} threshold's, its gain the toggles and false alarms it "
      "saves:\n\n",
      o.hysteresis.on, o.hysteresis.off, o.hysteresis.off);
  md +=
      "| class | rule | events | detected | median lead | alarms | false alarms | per vehicle-hour | toggles per "
      "vehicle-s |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const ClassOpenLoop& c : o.classes) {
    const std::string code(data::to_code(c.action));
    md += "| " + code + " " + alarm_row(fmt::format("p >= {}", o.hysteresis.on), c.at_on).substr(1);
    md += "| " + code + " " + alarm_row(fmt::format("p >= {}", o.hysteresis.off), c.at_off).substr(1);
    md += "| " + code + " " +
          alarm_row(fmt::format("hysteresis {}/{}", o.hysteresis.on, o.hysteresis.off), c.hysteresis).substr(1);
  }
  md += "\nThreshold sweep (median lead / false alarms per vehicle-hour; `open_loop.png`):\n\n| threshold |";
  for (const ClassOpenLoop& c : o.classes) md += fmt::format(" {} |", data::to_code(c.action));
  md += "\n|---|";
  for (std::size_t i = 0; i < o.classes.size(); ++i) md += "---|";
  md += "\n";
  const std::size_t rows = o.classes.empty() ? 0 : o.classes.front().sweep.size();
  for (std::size_t r = 0; r < rows; ++r) {
    md += fmt::format("| {:.2f} |", o.classes.front().sweep[r].on);
    for (const ClassOpenLoop& c : o.classes)
      md += fmt::format(" {} / {:.1f} |", lead(c.sweep[r]), c.sweep[r].false_alarms_per_vehicle_hour);
    md += "\n";
  }
  return md;
}

}  // namespace

void write_open_loop_figure(const OpenLoopScores& scores, const std::filesystem::path& path) {
  render::LineChart leads{
      "Median lead time over the threshold sweep", "false alarms per vehicle-hour", "median lead time (s)", {}};
  render::LineChart recall{
      "Events detected over the threshold sweep", "false alarms per vehicle-hour", "share of events detected", {}};
  for (const ClassOpenLoop& c : scores.classes) {
    render::ChartSeries l{std::string(data::to_code(c.action)), {}, {}};
    render::ChartSeries d{std::string(data::to_code(c.action)), {}, {}};
    for (const AlarmScore& a : c.sweep) {
      l.x.push_back(a.false_alarms_per_vehicle_hour);
      l.y.push_back(a.median_lead_s.value_or(std::nan("")));
      d.x.push_back(a.false_alarms_per_vehicle_hour);
      d.y.push_back(a.events > 0 ? static_cast<double>(a.detected) / static_cast<double>(a.events) : std::nan(""));
    }
    leads.series.push_back(std::move(l));
    recall.series.push_back(std::move(d));
  }
  render::save_line_charts_png({leads, recall}, path);
}

void write_replay_predictions_csv(const ReplayRecord& record, const std::filesystem::path& path) {
  // One row per prediction (a per-step row each made a 240 s run of every vehicle 100 MB).
  std::string text = "VEHICLE,MADE_AT,ROUND,SEQUENCE";
  for (std::size_t k = 1; k <= kReplayFutureSteps; ++k)
    for (const data::Action a : data::all_actions) text += fmt::format(",{}{}", data::to_code(a), k);
  text += '\n';
  text.reserve(text.size() + record.predictions.size() * (kReplayFutureSteps * data::action_count * 6 + 40));
  std::vector<float> flat;
  for (std::size_t i = 0; i < record.predictions.size(); ++i) {
    const OnlinePrediction& p = record.predictions[i];
    flat.clear();
    for (const auto& row : p.probabilities) flat.insert(flat.end(), row.begin(), row.end());
    const std::vector<predictor::ScoredSequence> best = predictor::most_likely_sequences(flat, 1);
    // The sequence has commas: ';' between its actions keeps the CSV plain.
    std::string sequence;
    for (const data::Action a : best.front().actions) {
      if (!sequence.empty()) sequence += ';';
      sequence += data::to_code(a);
    }
    text += fmt::format("{},{:.3f},{:.3f},{}", p.vehicle_id, p.made_at_s, record.prediction_round_s[i], sequence);
    for (const float v : flat) text += fmt::format(",{:.3f}", v);
    text += '\n';
  }
  write_file_atomically(path, text);
}

void write_replay_metrics(const ReplayRecord& record, const ReplayScores& scores, const ReplaySummary& summary,
                          const ReplayReportInputs& inputs, const std::filesystem::path& path) {
  json egos = json::array();
  for (const EgoSpan& e : record.egos) egos.push_back({{"id", e.id}, {"from_s", e.from_s}, {"to_s", e.to_s}});
  const ReplayOptions& o = inputs.options;
  json by_load = json::array();
  for (const LoadBand& b : load_bands(record, o.every_s))
    by_load.push_back({{"min_predictions", b.min_predictions},
                       {"max_predictions", b.max_predictions},
                       {"rounds", b.rounds},
                       {"mean_predictions", b.predictions},
                       {"real_time_factor", b.real_time_factor},
                       {"prediction_share", b.prediction_share}});
  const json out = {{"scenario", inputs.scenario.name},
                    {"scenario_file", o.scenario.string()},
                    {"seed", inputs.draws.seed},
                    {"engine", inputs.engine},
                    {"model", o.model.string()},
                    {"model_name", inputs.model_name},
                    {"ego", {{"selection", o.ego.describe()}, {"egos", egos}}},
                    {"radius_m", o.radius_m},
                    {"every_s", o.every_s},
                    {"input_smoothing", smoothing_name(o.input_smoothing)},
                    {"duration_s", record.simulated_s},
                    {"counts",
                     {{"rounds", record.rounds},
                      {"predictions", record.predictions.size()},
                      {"skipped_short_history", record.skips.short_history},
                      {"skipped_gap", record.skips.gap},
                      {"vehicles", record.truth.vehicles.size()},
                      {"recorded_samples", record.recorded_samples},
                      {"dropped_samples", record.dropped_samples},
                      {"teleports", record.teleports},
                      {"recording_tracks", scores.recording_tracks},
                      {"labelable_tracks", scores.labelable_tracks}}},
                    {"speed",
                     {{"simulated_s", record.simulated_s},
                      {"wall_s", record.wall_s},
                      {"real_time_factor", summary.real_time_factor},
                      {"prediction_share", summary.prediction_share},
                      {"network_share", record.wall_s > 0 ? record.network_s / record.wall_s : 0.0},
                      {"threads", o.threads},
                      {"by_predictions_per_round", by_load}}},
                    {"sumo_truth", truth_json(scores.sumo)},
                    {"labeler", truth_json(scores.labeler)},
                    {"anticipation",
                     {{"threshold", scores.threshold},
                      {"lane_changes", anticipation_json(scores.lane_changes)},
                      {"turns", anticipation_json(scores.turns)}}},
                    {"partial_futures", "scored on the steps that exist (AP); left out of top-N"},
                    {"predictor", predictor_kind_name(o.predictor.kind)},
                    {"open_loop", open_loop_json(scores.open_loop)},
                    {"video", summary.video.empty() ? json(nullptr) : json(summary.video.string())}};
  write_file_atomically(path, out.dump(2) + "\n");
}

void write_replay_report(const ReplayRecord& record, const ReplayScores& scores, const ReplaySummary& summary,
                         const ReplayReportInputs& inputs, const std::filesystem::path& path) {
  const ReplayOptions& o = inputs.options;
  std::string md =
      fmt::format("# Replay: {} seed {}, model {}\n\n", inputs.scenario.name, inputs.draws.seed, inputs.model_name);
  md += fmt::format(
      "Online predictions inside a running SUMO simulation ({}): every {} s, the vehicles within {} m of the ego "
      "(ego: {}{}) predicted from the noisy recording up to then only, scored after the run.\n\n",
      inputs.engine, o.every_s, o.radius_m, o.ego.describe(),
      record.egos.empty() ? std::string()
                          : fmt::format("; {} ego span(s), first {} from {:.1f} s", record.egos.size(),
                                        record.egos.front().id, record.egos.front().from_s));
  md += "```\n";
  md += fmt::format(
      "actseq replay --scenario {} {} --ego {} --radius {} --every {} --seed {} --duration {} "
      "--input-smoothing {} --threads {} --out {}{}{}\n",
      o.scenario.string(), predictor_options(o), o.ego.kind == EgoSelection::Kind::id ? o.ego.id : o.ego.describe(),
      o.radius_m, o.every_s, inputs.draws.seed, record.simulated_s, smoothing_name(o.input_smoothing), o.threads,
      o.out.string(), o.video ? "" : " --no-video",
      o.hysteresis.on == HysteresisThresholds{}.on && o.hysteresis.off == HysteresisThresholds{}.off
          ? std::string()
          : fmt::format(" --hysteresis {},{}", o.hysteresis.on, o.hysteresis.off));
  md += "```\n\n";
  md += "## Speed\n\n";
  md += fmt::format(
      "{:.0f} simulated s in {:.1f} wall s: real-time factor **{:.2f}** (simulated s per wall s, the whole loop: "
      "SUMO, recording, samples, network); prediction {:.0f} % of the wall time (network {:.0f} %), {} LibTorch "
      "thread(s).\n\n",
      record.simulated_s, record.wall_s, summary.real_time_factor, 100 * summary.prediction_share,
      record.wall_s > 0 ? 100 * record.network_s / record.wall_s : 0.0, o.threads);
  md +=
      "By predictions per round (the loop's wall time from one round to the next, its simulation steps "
      "included):\n\n| predictions per round | rounds | mean | real-time factor | prediction share |\n"
      "|---|---|---|---|---|\n";
  for (const LoadBand& b : load_bands(record, o.every_s))
    md += fmt::format("| {}-{} | {} | {:.1f} | {:.2f} | {:.0f} % |\n", b.min_predictions,
                      b.max_predictions >= 1000000 ? std::string("") : std::to_string(b.max_predictions), b.rounds,
                      b.predictions, b.real_time_factor, 100 * b.prediction_share);
  md += "\n## Counts\n\n";
  md += fmt::format(
      "{} rounds, {} predictions; skipped: {} with less than 2 s of recording, {} with a gap; {} vehicles, {} "
      "recorded samples ({} dropped by the detector), {} teleports; the labeler labeled {} of {} recorded "
      "tracks.\n\n",
      record.rounds, record.predictions.size(), record.skips.short_history, record.skips.gap,
      record.truth.vehicles.size(), record.recorded_samples, record.dropped_samples, record.teleports,
      scores.labelable_tracks, scores.recording_tracks);
  md += "## Per-step AP (%)\n\n";
  std::vector<std::pair<std::string, const eval::StepMetrics*>> rows = {{"SUMO truth, 0-3 s", &scores.sumo.steps},
                                                                        {"labeler, 0-3 s", &scores.labeler.steps}};
  for (std::size_t b = 0; b < kLeadBands.size(); ++b)
    rows.emplace_back(fmt::format("SUMO truth, {}", kLeadBands[b].name), &scores.sumo.by_lead[b]);
  for (std::size_t b = 0; b < kLeadBands.size(); ++b)
    rows.emplace_back(fmt::format("labeler, {}", kLeadBands[b].name), &scores.labeler.by_lead[b]);
  md += eval::ap_table_markdown(rows);
  md += fmt::format(
      "\nAgainst the SUMO truth: {} predictions scored; {} of vehicles SUMO cannot label (u-turn, teleport), {} "
      "with no future step in the run; {} future steps past the end of a vehicle's truth not scored. Against the "
      "labeler (the whole recording, bidirectional): {} scored, {} of unlabelable tracks, {} with no future step, {} "
      "steps missing. A prediction whose 3 s run past the end is scored on the steps that exist here and left out "
      "of the top-N tables.\n\n",
      scores.sumo.predictions, scores.sumo.without_truth, scores.sumo.past_end, scores.sumo.missing_steps,
      scores.labeler.predictions, scores.labeler.without_truth, scores.labeler.past_end, scores.labeler.missing_steps);
  md += fmt::format("## Top-N ordered sequences (%), SUMO truth ({} predictions with all 30 steps)\n\n",
                    scores.sumo.full_future);
  md += eval::sequence_table_markdown(scores.sumo.sequences);
  md += fmt::format("\n## Top-N ordered sequences (%), labeler ({} predictions with all 30 steps)\n\n",
                    scores.labeler.full_future);
  md += eval::sequence_table_markdown(scores.labeler.sequences);
  md += fmt::format(
      "\n## Anticipation (SUMO truth)\n\nFor every true lane change and turn: the earliest prediction made in the 3 s "
      "before it began that gave it p >= {} at some future step. Observed: predicted at least once in those 3 s.\n\n",
      scores.threshold);
  md += "| maneuver | events | observed | anticipated | never | median anticipation |\n|---|---|---|---|---|---|\n";
  md += anticipation_row("lane change", scores.lane_changes);
  md += anticipation_row("turn", scores.turns);
  md += fmt::format(
      "\nmAP: SUMO truth {} %, labeler {} %.\n\n## How the inputs were made\n\nAs the SUMO dataset build: 2 s "
      "windows (20 steps at 10 Hz), {} over each agent's observed samples only (nothing after t0), neighbours "
      "within 50 m, the same rasterizer. The recording is the recording model applied online "
      "(sim/online_recording.hpp): the same detector noise, stream for stream; the scenario's driver behaviour "
      "with its offsets averaged over the trailing 1 s instead of a centred 1 s, and no cut tracks.\n",
      percent(scores.sumo.steps.mean_ap), percent(scores.labeler.steps.mean_ap),
      o.input_smoothing == labeler::SmoothingMode::causal
          ? "the labeler's forward filter alone (--input-smoothing forward; the datasets smooth both ways)"
          : "the labeler's smoother (forward filter and backward pass, as the datasets)");
  md += open_loop_markdown(scores.open_loop);
  if (!summary.video.empty()) md += fmt::format("\nVideo: `{}`.\n", summary.video.filename().string());
  write_file_atomically(path, md);
}

}  // namespace actseq::replay
