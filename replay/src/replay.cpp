// `actseq replay` end to end: scenario -> SUMO (libsumo) stepped with online predictions -> scores -> files, video.
#include "actseq/replay/replay.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/core/staged_outputs.hpp"
#include "actseq/predictor/ordered_sequences.hpp"
#include "actseq/render/canvas.hpp"
#include "actseq/render/replay_video.hpp"
#include "actseq/replay/replay_online.hpp"
#include "actseq/replay/replay_scoring.hpp"
#include "actseq/sim/libsumo_simulator.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/sim/scenario_build.hpp"
#include "replay_report.hpp"

namespace actseq::replay {

namespace fs = std::filesystem;

float OnlinePrediction::max_probability(data::Action action, double horizon_s) const {
  const auto steps = static_cast<std::size_t>(
      std::clamp(std::floor(horizon_s / 0.1 + 1e-6), 0.0, static_cast<double>(kReplayFutureSteps)));
  float best = 0;
  for (std::size_t k = 0; k < steps; ++k) best = std::max(best, probabilities[k][static_cast<std::size_t>(action)]);
  return best;
}

EgoSelection EgoSelection::parse(const std::string& text) {
  if (text.empty()) throw ConfigError("--ego: give a vehicle id, auto or none");
  if (text == "auto") return {Kind::automatic, {}};
  if (text == "none") return {Kind::none, {}};
  return {Kind::id, text};
}

std::string EgoSelection::describe() const {
  switch (kind) {
    case Kind::automatic:
      return "auto";
    case Kind::none:
      return "none";
    case Kind::id:
      break;
  }
  return "id " + id;
}

void ReplayOptions::validate() const {
  if (scenario.empty()) throw ConfigError("replay: no --scenario given");
  predictor.validate();
  if (predictor.kind == PredictorKind::network && model.empty()) throw ConfigError("replay: no --model given");
  if (predictor.kind != PredictorKind::network && !model.empty())
    throw ConfigError(
        fmt::format("--model is only for --predictor network (not {})", predictor_kind_name(predictor.kind)));
  if (out.empty()) throw ConfigError("replay: no --out given");
  if (!(std::isfinite(radius_m) && radius_m > 0)) throw ConfigError(fmt::format("--radius {} is not > 0 m", radius_m));
  if (!(std::isfinite(every_s) && every_s > 0)) throw ConfigError(fmt::format("--every {} is not > 0 s", every_s));
  if (duration_s && !(std::isfinite(*duration_s) && *duration_s > 0))
    throw ConfigError(fmt::format("--duration {} is not > 0 s", *duration_s));
  if (ego.kind == EgoSelection::Kind::id && ego.id.empty()) throw ConfigError("--ego names no vehicle");
  if (threads == 0) throw ConfigError("--threads must be at least 1");
  hysteresis.validate();
  if (ego_control) {
    if (ego.kind == EgoSelection::Kind::none) throw ConfigError("--ego-policy needs an ego (not --ego none)");
    if (on_step) throw ConfigError("replay: an ego policy and a step hook both control the ego: give one");
    ego_control->validate();
  }
}

namespace {

using Clock = std::chrono::steady_clock;

// First non-cruise action of a sequence, or cruise (what the video colours a vehicle by).
data::Action first_maneuver(const std::vector<data::Action>& sequence) {
  for (const data::Action a : sequence)
    if (a != data::Action::cruise) return a;
  return data::Action::cruise;
}

// The video's frames: each vehicle with its latest prediction (from a round at or before the frame) and the truth of
// the same 3 s.
std::size_t most_eventful_frame(const std::vector<render::ReplayFrame>& frames) {
  std::size_t best = 0;
  std::size_t best_count = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto count = static_cast<std::size_t>(std::ranges::count_if(
        frames[i].vehicles, [](const auto& v) { return v.predicted && *v.predicted != data::Action::cruise; }));
    if (count > best_count) {
      best = i;
      best_count = count;
    }
  }
  return best;
}

std::vector<render::ReplayFrame> video_frames(const ReplayRecord& record) {
  std::unordered_map<std::string, const sim::VehicleTruth*> truth;
  for (const sim::VehicleTruth& v : record.truth.vehicles) truth.emplace(v.id, &v);
  std::unordered_map<std::string, std::size_t> latest;  // vehicle -> index into record.predictions
  std::unordered_map<std::string, double> latest_round;
  std::size_t next = 0;
  std::vector<render::ReplayFrame> frames;
  frames.reserve(record.frames.size());
  for (const FrameSnapshot& snapshot : record.frames) {
    double last_round_s = -1;
    while (next < record.predictions.size() && record.prediction_round_s[next] <= snapshot.time_s + 1e-6) {
      latest[record.predictions[next].vehicle_id] = next;
      latest_round[record.predictions[next].vehicle_id] = record.prediction_round_s[next];
      ++next;
    }
    if (next > 0) last_round_s = record.prediction_round_s[next - 1];
    render::ReplayFrame frame;
    frame.time_s = snapshot.time_s;
    for (const VehicleSnapshot& v : snapshot.vehicles) {
      render::ReplayVehicle out;
      out.id = v.id;
      out.centre = v.centre_m;
      out.heading_rad = v.heading_rad;
      out.length_m = v.length_m;
      out.is_ego = !snapshot.ego_id.empty() && v.id == snapshot.ego_id;
      const auto found = latest.find(v.id);
      if (found != latest.end()) {
        const OnlinePrediction& p = record.predictions[found->second];
        std::vector<float> flat;
        for (const auto& row : p.probabilities) flat.insert(flat.end(), row.begin(), row.end());
        const std::vector<predictor::ScoredSequence> best = predictor::most_likely_sequences(flat, 1);
        out.predicted = first_maneuver(best.front().actions);
        out.predicted_sequence = data::format_sequence(best.front().actions);
        for (std::size_t a = 0; a < data::action_count; ++a)
          out.class_probability[a] = p.max_probability(data::all_actions[a]);
        // A neighbour: predicted in the latest round, around an ego.
        out.is_neighbour = !snapshot.ego_id.empty() && !out.is_ego && latest_round[v.id] >= last_round_s - 1e-6;
        const auto t = truth.find(v.id);
        if (t != truth.end() && t->second->labelable()) {
          std::vector<data::Action> future;
          for (const sim::TruthSample& s : t->second->samples)
            if (s.t_s > p.made_at_s + 1e-6 && s.t_s <= p.made_at_s + 3.0 + 1e-6 && s.action)
              future.push_back(*s.action);
          if (!future.empty()) {
            const std::vector<data::Action> sequence = data::ordered_sequence(future);
            out.truth = first_maneuver(sequence);
            out.true_sequence = data::format_sequence(sequence);
          }
        }
      }
      frame.vehicles.push_back(std::move(out));
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace

ReplaySummary run_replay(const ReplayOptions& options) {
  options.validate();
  // DIR is replaced as a whole, so no input may lie inside it.
  IoPaths()
      .input_file("--scenario", options.scenario)
      .input_folder("--model", options.model)
      .input_folder("--knn-data", options.predictor.knn_data)
      .input_file("--oracle-reference",
                  options.ego_control ? options.ego_control->reference_file : std::filesystem::path())
      .output_folder("--out", options.out, FolderWrite::replaced)
      .check();
  std::optional<EgoRunOptions> ego_control = options.ego_control;
  if (ego_control && !ego_control->reference_file.empty())
    ego_control->reference =
        parse_lane_changes_csv(read_file(ego_control->reference_file), ego_control->reference_file.string());
  const sim::Scenario scenario = sim::read_scenario(options.scenario);
  const auto report = [&](const ReplayProgress& p) {
    if (options.progress) options.progress(p);
  };
  // The predictor before SUMO starts (what it throws stops the run): the network, or a rule (the map heuristic
  // needs the scenario's lane graph and is made with it below).
  std::unique_ptr<BatchPredictor> network;
  std::unique_ptr<predictor::SamplePredictor> rule;
  switch (options.predictor.kind) {
    case PredictorKind::network:
      if (!options.load_model) throw InternalError("replay: ReplayOptions::load_model is not set");
      network = options.load_model(options.model, options.threads);
      break;
    case PredictorKind::knn:
      rule = fit_knn(options.predictor, kReplayFutureSteps);
      break;
    case PredictorKind::cruise:
      rule = std::make_unique<CruisePredictor>(kReplayFutureSteps);
      break;
    case PredictorKind::map_heuristic:
      break;
  }

  ReplayLoopParams loop;
  loop.ego = options.ego;
  loop.auto_ego = options.auto_ego;
  loop.radius_m = options.radius_m;
  loop.every_s = options.every_s;
  loop.duration_s = options.duration_s.value_or(scenario.duration_s);
  loop.step_s = scenario.step_s;
  loop.noise.driver = scenario.driver_behaviour;  // the recording model of `sim run` and the SUMO dataset build
  loop.city = scenario.name;
  loop.frame_every_s = options.video ? scenario.step_s : 0.0;
  loop.validate();

  StagedOutputs outputs;
  const fs::path staged = outputs.replacement_folder(options.out);
  sim::PreparedScenario prepared =
      sim::prepare_scenario(scenario, options.seed.value_or(scenario.seed), loop.duration_s, staged / "sumo");
  prepared.config.show_sumo_warnings = options.sumo_warnings;
  loop.noise_seed = prepared.draws.noise_seed;
  OnlinePredictorParams predictor_params;
  predictor_params.sample.input_smoothing = options.input_smoothing;
  if (options.predictor.kind == PredictorKind::map_heuristic)
    rule = std::make_unique<LaneGraphHeuristic>(prepared.graph, options.predictor.map, kReplayFutureSteps,
                                                predictor_params.sample.window.step_s);
  OnlinePredictor predictor = network ? OnlinePredictor(prepared.graph, *network, predictor_params)
                                      : OnlinePredictor(prepared.graph, *rule, predictor_params);

  sim::LibsumoSimulator simulator;
  simulator.start(prepared.config);
  const std::string engine = simulator.engine_version();
  std::optional<EgoRun> ego_run;  // the ego under a policy, observed (and controlled) every step
  if (ego_control) ego_run.emplace(*ego_control);
  ReplayRecord record =
      run_replay_loop(simulator, prepared.graph, loop, predictor, ego_run ? ego_run->hook() : options.on_step, report);
  simulator.close();
  if (options.ego.kind == EgoSelection::Kind::id && record.egos.empty())
    throw ConfigError(
        fmt::format("--ego {}: no such vehicle was on the road in the {} s run", options.ego.id, loop.duration_s));

  ReplayProgress scoring;
  scoring.stage = "score";
  scoring.sim_time_s = scoring.end_s = record.simulated_s;
  scoring.predictions = record.predictions.size();
  report(scoring);
  ReplayScores scores = score_replay(record, prepared.graph, pipeline::SampleParams{}.labeler, options.threads);
  OpenLoopParams open_loop;
  open_loop.hysteresis = options.hysteresis;
  open_loop.period_s = options.every_s;
  scores.open_loop = score_open_loop(record.predictions, truth_actions(record.truth), open_loop);

  ReplaySummary summary;
  summary.ego_id = record.egos.empty() ? std::string() : record.egos.front().id;
  summary.simulated_s = record.simulated_s;
  summary.wall_s = record.wall_s;
  summary.real_time_factor = record.wall_s > 0 ? record.simulated_s / record.wall_s : 0;
  summary.prediction_share = record.wall_s > 0 ? record.prediction_s / record.wall_s : 0;
  summary.predictions = record.predictions.size();
  summary.skipped_short = record.skips.short_history;
  summary.mean_ap_truth = scores.sumo.steps.mean_ap;
  summary.mean_ap_labeler = scores.labeler.steps.mean_ap;

  ReplayReportInputs inputs{options, scenario, prepared.draws, engine, network ? network->name() : rule->name(), loop};
  write_replay_predictions_csv(record, staged / "predictions.csv");

  if (options.video && !record.frames.empty()) {
    render::ReplayVideoOptions video;
    if (options.ego.kind == EgoSelection::Kind::none)
      video.view = render::FixedView{prepared.graph.bounds()};
    else
      video.view = render::FollowEgoView{options.radius_m};
    video.frames_per_second = 1.0 / scenario.step_s;
    video.title = fmt::format("{} seed {}", scenario.name, prepared.draws.seed);
    video.expected_frames = record.frames.size();
    video.progress = [&](std::size_t done, std::size_t total) {
      ReplayProgress p;
      p.stage = "render";
      p.frames_done = done;
      p.frames_total = total;
      report(p);
    };
    video.notice = [&](const std::string& line) { std::fprintf(stderr, "replay: %s\n", line.c_str()); };
    const std::vector<render::ReplayFrame> frames = video_frames(record);
    // still.png, for reports that cannot show a video: the frame where the most vehicles are predicted to do
    // something else than cruise (the first of them).
    render::save_png(render::draw_replay_frame(prepared.graph, frames[most_eventful_frame(frames)], video),
                     staged / "still.png");
    const render::ReplayVideoResult written =
        render::render_replay_video(staged / "video.mp4", prepared.graph, frames, std::move(video));
    summary.video = options.out / written.path.filename();
  }
  write_open_loop_figure(scores.open_loop, staged / "open_loop.png");
  write_replay_metrics(record, scores, summary, inputs, staged / "metrics.json");
  write_replay_report(record, scores, summary, inputs, staged / "report.md");
  if (ego_run) {
    summary.ego_run = std::move(*ego_run).finish(record.simulated_s);
    write_ego_outputs(*summary.ego_run, staged);
  }
  outputs.commit();
  return summary;
}

}  // namespace actseq::replay
