// The replay's online loop: recording, ego choice, prediction rounds, the ego's hook.
#include "actseq/replay/replay_online.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <unordered_set>
#include <utility>

#include "actseq/core/error.hpp"
#include "actseq/data/window.hpp"
#include "actseq/sim/online_recording.hpp"
#include "actseq/sim/signal_recorder.hpp"

namespace actseq::replay {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Timestamps are simulation step times; comparisons allow for their rounding.
constexpr double kTimeTolerance_s = 1e-6;

// Who the ego is at each step (EgoSelection, AutoEgoRule).
class EgoTracker {
 public:
  EgoTracker(EgoSelection selection, AutoEgoRule rule) : selection_(std::move(selection)), rule_(rule) {}

  // After each step: `on_road` the vehicles on the road now. Returns the ego's id (empty: none now).
  const std::string& update(double now_s, const std::vector<std::string>& on_road) {
    const std::unordered_set<std::string> present(on_road.begin(), on_road.end());
    if (selection_.kind == EgoSelection::Kind::none) return current_;
    if (selection_.kind == EgoSelection::Kind::id) {
      current_ = present.contains(selection_.id) ? selection_.id : std::string();
      return current_;
    }
    // Automatic: new vehicles after the warm-up queue up in order of appearance (SUMO's id order within a step).
    for (const std::string& id : on_road) {
      if (!seen_.insert(id).second) continue;
      if (now_s >= rule_.warmup_s - kTimeTolerance_s) candidates_.push_back({id, now_s});
    }
    if (!current_.empty() && present.contains(current_)) return current_;
    current_.clear();
    // Candidates that left the road before living long enough are dropped; the first that did becomes the ego.
    while (!candidates_.empty()) {
      const Candidate& front = candidates_.front();
      if (!present.contains(front.id)) {
        candidates_.pop_front();
        continue;
      }
      if (now_s - front.first_seen_s >= rule_.min_life_s - kTimeTolerance_s) {
        current_ = front.id;
        candidates_.pop_front();
      }
      break;
    }
    return current_;
  }

 private:
  struct Candidate {
    std::string id;
    double first_seen_s = 0;
  };
  EgoSelection selection_;
  AutoEgoRule rule_;
  std::unordered_set<std::string> seen_;
  std::deque<Candidate> candidates_;
  std::string current_;
};

std::size_t whole_steps(double seconds, double step_s) {
  return static_cast<std::size_t>(std::llround(seconds / step_s));
}

}  // namespace

LiveRecording::LiveRecording(std::string city) { scene_.city = std::move(city); }

void LiveRecording::add(const std::string& vehicle_id, const data::TrackSample& sample) {
  auto [it, inserted] = index_.try_emplace(vehicle_id, scene_.tracks.size());
  if (inserted) scene_.tracks.push_back({vehicle_id, data::ObjectType::others, {}});
  data::Track& track = scene_.tracks[it->second];
  if (!track.samples.empty() && !(sample.t_s > track.samples.back().t_s))
    throw InternalError(fmt::format("live recording of {}: sample at {} s does not follow {} s", vehicle_id, sample.t_s,
                                    track.samples.back().t_s));
  track.samples.push_back(sample);
}

std::optional<std::size_t> LiveRecording::find(const std::string& vehicle_id) const {
  const auto it = index_.find(vehicle_id);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

void OnlinePredictorParams::validate() const {
  sample.validate();
  if (sample.window.future_steps != kReplayFutureSteps)
    throw ConfigError(fmt::format("replay: the window must have {} future steps (the network's), not {}",
                                  kReplayFutureSteps, sample.window.future_steps));
  if (batch_size == 0) throw ConfigError("replay: batch size must be at least 1");
}

std::optional<data::Sample> online_sample(const pipeline::WindowSampler& sampler, const data::Scene& scene,
                                          std::size_t target, double now_s, const data::WindowSpec& spec,
                                          OnlineSkips& skips) {
  const data::Track& track = scene.tracks.at(target);
  if (track.samples.empty() || now_s - track.samples.back().t_s > spec.max_gap_s + kTimeTolerance_s) {
    ++skips.gap;  // the detector has lost it for now
    return std::nullopt;
  }
  const double t0 = track.samples.back().t_s;
  const std::span<const data::TrackSample> observed = data::observed_part(track, t0, spec);
  if (observed.front().t_s > t0 - spec.observed_span_s() + spec.edge_tolerance_s) {
    ++skips.short_history;
    return std::nullopt;
  }
  for (std::size_t k = 1; k < observed.size(); ++k)
    if (observed[k].t_s - observed[k - 1].t_s > spec.max_gap_s + kTimeTolerance_s) {
      ++skips.gap;
      return std::nullopt;
    }
  return data::assemble_inputs(sampler.observed_content(target, t0), spec);
}

OnlinePredictor::OnlinePredictor(const map::LaneGraph& graph, BatchPredictor& model, OnlinePredictorParams params)
    : graph_(graph), network_(&model), params_(std::move(params)), rasterizer_(std::in_place, model.raster_spec()) {
  params_.validate();
}

OnlinePredictor::OnlinePredictor(const map::LaneGraph& graph, const predictor::SamplePredictor& model,
                                 OnlinePredictorParams params)
    : graph_(graph), sample_model_(&model), params_(std::move(params)) {
  params_.validate();
  if (model.steps() != kReplayFutureSteps)
    throw ConfigError(fmt::format("replay: predictor {} predicts {} steps, the replay needs {}", model.name(),
                                  model.steps(), kReplayFutureSteps));
}

double OnlinePredictor::predict_batch(std::span<const data::Sample> samples, std::vector<float>& out) {
  const std::size_t n = samples.size();
  const std::size_t values = kReplayFutureSteps * data::action_count;
  if (sample_model_ != nullptr) {
    const Clock::time_point start = Clock::now();
    out.assign(n * values, 0.0F);
    for (std::size_t i = 0; i < n; ++i)
      sample_model_->predict(samples[i], std::span<float>(out).subspan(i * values, values));
    return seconds_since(start);
  }
  const std::size_t floats = rasterizer_->spec().floats_per_sample();
  rasters_.resize(n * floats);
  for (std::size_t i = 0; i < n; ++i) {
    // The states a dataset sample of the same t0 draws (draw_sample): its observed steps, the window's step length.
    sample_signals_.clear();
    if (signals_) predictor::sample_signals(samples[i], *signals_, params_.sample.window.step_s, sample_signals_);
    rasterizer_->render(samples[i], &graph_, 0.0, std::span<float>(rasters_).subspan(i * floats, floats),
                        sample_signals_);
  }
  const Clock::time_point start = Clock::now();
  out = network_->predict(std::span<const float>(rasters_.data(), n * floats), n);
  return seconds_since(start);
}

bool OnlinePredictor::draws_traffic_lights() const {
  return rasterizer_ && rasterizer_->spec().lane_layers.traffic_lights && rasterizer_->spec().groups.map;
}

void OnlinePredictor::update_signals(const data::SignalRecord* record) {
  if (record == nullptr) {
    signals_.reset();
    signal_rows_ = 0;
    return;
  }
  if (signals_ && record->changes.size() == signal_rows_) return;
  signals_ = predictor::resolve_signals(*record, graph_);
  signal_rows_ = record->changes.size();
}

OnlinePredictor::Round OnlinePredictor::predict(const data::Scene& recording, std::span<const std::size_t> targets,
                                                double now_s, const data::SignalRecord* signals) {
  Round round;
  const Clock::time_point start = Clock::now();
  if (draws_traffic_lights()) update_signals(signals);
  const data::WindowSpec& spec = params_.sample.window;
  // The dataset build's sampler over the recording as it is now: the same neighbours, smoothing and assembly.
  const pipeline::WindowSampler sampler(graph_, recording, recording.city, recording.city, params_.sample);
  std::vector<data::Sample> samples;
  samples.reserve(targets.size());
  for (const std::size_t target : targets)
    if (std::optional<data::Sample> sample = online_sample(sampler, recording, target, now_s, spec, round.skips))
      samples.push_back(std::move(*sample));

  const std::size_t steps = kReplayFutureSteps;
  round.predictions.reserve(samples.size());
  std::vector<float> probabilities;
  for (std::size_t first = 0; first < samples.size(); first += params_.batch_size) {
    const std::size_t n = std::min(params_.batch_size, samples.size() - first);
    const std::span<const data::Sample> batch = std::span<const data::Sample>(samples).subspan(first, n);
    round.network_s += predict_batch(batch, probabilities);
    if (probabilities.size() != n * steps * data::action_count)
      throw InternalError(
          fmt::format("replay: the network returned {} values for {} samples", probabilities.size(), n));
    for (std::size_t i = 0; i < n; ++i) {
      OnlinePrediction p;
      p.vehicle_id = samples[first + i].target_id;
      p.made_at_s = samples[first + i].t0_s;
      for (std::size_t k = 0; k < steps; ++k)
        for (std::size_t a = 0; a < data::action_count; ++a)
          p.probabilities[k][a] = probabilities[((i * steps) + k) * data::action_count + a];
      round.predictions.push_back(std::move(p));
    }
  }
  round.sample_s = seconds_since(start) - round.network_s;
  return round;
}

void ReplayLoopParams::validate() const {
  const auto positive = [](double v, const char* what) {
    if (!(std::isfinite(v) && v > 0)) throw ConfigError(fmt::format("replay: {} must be > 0, got {}", what, v));
  };
  positive(radius_m, "--radius");
  positive(every_s, "--every");
  positive(duration_s, "--duration");
  positive(step_s, "the step length");
  const auto whole = [&](double v, const char* what) {
    const double steps = v / step_s;
    if (std::abs(steps - std::round(steps)) > 1e-6 || std::round(steps) < 1)
      throw ConfigError(fmt::format("replay: {} {} s is not a whole number of {} s steps", what, v, step_s));
  };
  whole(every_s, "--every");
  if (frame_every_s != 0) whole(frame_every_s, "the frame period");
  if (ego.kind == EgoSelection::Kind::id && ego.id.empty()) throw ConfigError("replay: --ego names no vehicle");
  if (!(auto_ego.warmup_s >= 0 && auto_ego.min_life_s >= 0))
    throw ConfigError("replay: the auto ego's warm-up and minimum life must be >= 0 s");
  noise.validate();
}

ReplayRecord run_replay_loop(sim::Simulator& simulator, const map::LaneGraph& graph, const ReplayLoopParams& params,
                             OnlinePredictor& predictor, const StepHook& on_step,
                             const std::function<void(const ReplayProgress&)>& progress) {
  params.validate();
  const Clock::time_point start = Clock::now();
  const std::size_t steps = whole_steps(params.duration_s, params.step_s);
  const std::size_t round_steps = whole_steps(params.every_s, params.step_s);
  const std::size_t frame_steps = params.frame_every_s > 0 ? whole_steps(params.frame_every_s, params.step_s) : 0;
  const std::size_t steps_per_second = std::max<std::size_t>(1, whole_steps(1.0, params.step_s));

  sim::GroundTruthRecorder truth(graph, params.step_s, steps);
  sim::OnlineRecorder recorder(graph, params.noise, params.noise_seed);
  LiveRecording live(params.city);
  // The live traffic-light states, kept as a dataset build keeps them, only for a network that draws them.
  std::optional<sim::SignalRecorder> signals;
  if (predictor.draws_traffic_lights()) signals.emplace(params.step_s);
  EgoTracker egos(params.ego, params.auto_ego);
  std::unordered_map<std::string, double> lengths_m;  // VehicleInfo is constant: asked once per vehicle
  ReplayRecord record;
  std::vector<OnlinePrediction> latest;  // the most recent round's
  std::vector<OnlinePrediction> neighbours;
  Clock::time_point previous_round = start;

  for (std::size_t step = 1; step <= steps; ++step) {
    simulator.step();
    truth.observe(simulator);
    if (signals) signals->observe(simulator, step);
    const double now_s = simulator.time_s();
    const std::vector<std::string> on_road = simulator.vehicle_ids();
    const bool frame_step = frame_steps > 0 && step % frame_steps == 0;
    FrameSnapshot frame;
    frame.time_s = now_s;
    for (const std::string& id : on_road) {
      const sim::VehicleState state = simulator.vehicle_state(id);
      auto length = lengths_m.find(id);
      if (length == lengths_m.end()) length = lengths_m.emplace(id, simulator.vehicle_info(id).length_m).first;
      const double heading = sim::heading_from_sumo_angle(state.angle_deg);
      const geometry::Point centre = sim::vehicle_centre(state.front_m, heading, length->second);
      // The lane at the front, not the centre's as the truth times it: the online recorder cannot wait for it.
      if (const auto sample = recorder.record(id, {now_s, centre.x(), centre.y()}, graph.find(state.lane_id)))
        live.add(id, *sample);
      if (frame_step) frame.vehicles.push_back({id, centre, heading, length->second});
    }

    const std::string& ego = egos.update(now_s, on_road);
    if (!ego.empty() && (record.egos.empty() || record.egos.back().id != ego ||
                         record.egos.back().to_s < now_s - params.step_s - kTimeTolerance_s))
      record.egos.push_back({ego, now_s, now_s});
    if (!ego.empty()) record.egos.back().to_s = now_s;
    frame.ego_id = ego;
    if (frame_step) record.frames.push_back(std::move(frame));

    if (step % round_steps == 0) {
      std::vector<std::size_t> targets;
      const std::optional<std::size_t> ego_track = ego.empty() ? std::nullopt : live.find(ego);
      const bool predict_all = params.ego.kind == EgoSelection::Kind::none;
      if (predict_all || ego_track) {
        const data::Scene& scene = live.scene();
        const double radius2 = params.radius_m * params.radius_m;
        for (const std::string& id : on_road) {
          const std::optional<std::size_t> track = live.find(id);
          if (!track) continue;  // nothing recorded yet (every sample so far dropped)
          if (!predict_all) {
            const data::TrackSample& a = scene.tracks[*track].samples.back();
            const data::TrackSample& b = scene.tracks[*ego_track].samples.back();
            if ((a.x_m - b.x_m) * (a.x_m - b.x_m) + (a.y_m - b.y_m) * (a.y_m - b.y_m) > radius2) continue;
          }
          targets.push_back(*track);
        }
        std::sort(targets.begin(), targets.end());  // recording order: independent of SUMO's id order
        const Clock::time_point round_start = Clock::now();
        OnlinePredictor::Round round = predictor.predict(scene, targets, now_s, signals ? &signals->record() : nullptr);
        const double round_wall_s = seconds_since(round_start);
        record.prediction_s += round_wall_s;
        record.round_timings.push_back({now_s, round.predictions.size(), seconds_since(previous_round), round_wall_s});
        previous_round = Clock::now();
        record.network_s += round.network_s;
        record.skips.merge(round.skips);
        ++record.rounds;
        latest = round.predictions;
        record.predictions.insert(record.predictions.end(), round.predictions.begin(), round.predictions.end());
        record.prediction_round_s.resize(record.predictions.size(), now_s);
      }
    }

    if (on_step && !ego.empty()) {
      const std::unordered_set<std::string> present(on_road.begin(), on_road.end());
      neighbours.clear();
      for (const OnlinePrediction& p : latest)
        if (p.vehicle_id != ego && present.contains(p.vehicle_id)) neighbours.push_back(p);
      std::sort(neighbours.begin(), neighbours.end(),
                [](const OnlinePrediction& a, const OnlinePrediction& b) { return a.vehicle_id < b.vehicle_id; });
      on_step(simulator, ego, now_s, neighbours);
    }

    if (progress && (step % steps_per_second == 0 || step == steps)) {
      ReplayProgress p;
      p.sim_time_s = now_s;
      p.end_s = static_cast<double>(steps) * params.step_s;
      p.predictions = record.predictions.size();
      p.skipped_short = record.skips.short_history;
      const double wall = seconds_since(start);
      p.real_time_factor = wall > 0 ? static_cast<double>(step) * params.step_s / wall : 0;
      progress(p);
    }
  }

  record.simulated_s = static_cast<double>(steps) * params.step_s;
  record.teleports = truth.teleports_seen();
  record.truth = std::move(truth).finish();
  record.recorded_samples = recorder.samples_in() - recorder.samples_dropped();
  record.dropped_samples = recorder.samples_dropped();
  record.recording = std::move(live).release();
  if (signals) record.signals = std::move(*signals).finish();
  record.wall_s = seconds_since(start);
  return record;
}

}  // namespace actseq::replay
