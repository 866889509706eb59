// The replay's ego hook: observe, decide, act, record; and the run's outputs.
#include "actseq/replay/ego_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"

namespace actseq::replay {

void EgoRunOptions::validate() const {
  gap.validate();
  metrics.validate();
  if (!(neighbour_radius_m >= 10 && neighbour_radius_m <= 500))
    throw ConfigError(fmt::format("ego: neighbour radius {} m is out of range [10, 500]", neighbour_radius_m));
  if (!(leader_range_m >= 10 && leader_range_m <= 1000))
    throw ConfigError(fmt::format("ego: leader range {} m is out of range [10, 1000]", leader_range_m));
  degradation.validate();
  if (degradation.degrades() && policy != EgoPolicy::oracle)
    throw ConfigError("ego: a degraded oracle needs the oracle policy");
}

EgoRun::EgoRun(EgoRunOptions options) : options_(std::move(options)), controller_(options_.gap), yield_(options_.gap) {
  options_.validate();
  if (options_.degradation.degrades()) {
    false_alarms_ = FalseAlarms(options_.reference, options_.degradation);
    options_.reference = degrade_timeline(options_.reference, options_.degradation);
  }
  report_.policy = options_.policy;
  report_.gap = options_.gap;
  report_.metric_params = options_.metrics;
  report_.degradation = options_.degradation;
}

StepHook EgoRun::hook() {
  return [this](sim::Simulator& simulator, const std::string& ego_id, double time_s,
                std::span<const OnlinePrediction> predictions) { on_step(simulator, ego_id, time_s, predictions); };
}

LaneChangeOutlook EgoRun::outlook_of(const std::string& vehicle_id, double time_s,
                                     std::span<const OnlinePrediction> predictions) const {
  switch (options_.policy) {
    case EgoPolicy::default_driver:
      return {};
    case EgoPolicy::oracle: {
      LaneChangeOutlook outlook = options_.reference.outlook(vehicle_id, time_s, options_.gap.horizon_s);
      const LaneChangeOutlook made_up = false_alarms_.outlook(vehicle_id, time_s, options_.gap.horizon_s);
      outlook.change_left = std::max(outlook.change_left, made_up.change_left);
      outlook.change_right = std::max(outlook.change_right, made_up.change_right);
      return outlook;
    }
    case EgoPolicy::prediction:
      break;
  }
  // The replay hands the latest prediction per vehicle, sorted by id; a neighbour without one (too short a
  // recording) is not expected to change lanes.
  const auto it = std::lower_bound(predictions.begin(), predictions.end(), vehicle_id,
                                   [](const OnlinePrediction& p, const std::string& id) { return p.vehicle_id < id; });
  if (it == predictions.end() || it->vehicle_id != vehicle_id) return {};
  return outlook_from_prediction(it->probabilities, it->made_at_s, time_s, options_.gap.horizon_s);
}

void EgoRun::on_step(sim::Simulator& simulator, const std::string& ego_id, double time_s,
                     std::span<const OnlinePrediction> neighbour_predictions) {
  if (report_.arrived_s) return;
  if (report_.ego_id.empty()) report_.ego_id = ego_id;
  if (ego_id != report_.ego_id)
    throw InternalError(fmt::format("ego: the replay's ego changed from {} to {}", report_.ego_id, ego_id));
  const std::vector<std::string> ids = simulator.vehicle_ids();
  if (std::find(ids.begin(), ids.end(), ego_id) == ids.end()) {
    const std::vector<std::string> arrived = simulator.arrived_ids();
    if (std::find(arrived.begin(), arrived.end(), ego_id) != arrived.end()) report_.arrived_s = time_s;
    return;  // arrived, or teleporting (the metrics see a gap in the series)
  }
  if (!report_.first_seen_s) report_.first_seen_s = time_s;

  const EgoView ego = observe_ego(simulator, ego_id);
  std::vector<NeighbourOutlook> neighbours;
  for (const std::string& id : ids) {
    if (id == ego_id) continue;
    const sim::VehicleState state = simulator.vehicle_state(id);
    lane_changes_.observe(time_s, id, state.lateral_speed_mps);
    if ((state.front_m - ego.front_m).norm() > options_.neighbour_radius_m) continue;
    const sim::VehicleRoad road = simulator.vehicle_road(id);
    const NeighbourView view{id,
                             road.road_id,
                             road.lane_index,
                             state.front_m,
                             simulator.vehicle_info(id).length_m,
                             state.speed_mps,
                             sim::heading_from_sumo_angle(state.angle_deg)};
    neighbours.push_back({view, outlook_of(id, time_s, neighbour_predictions)});
  }

  const std::optional<sim::Leader> leader = simulator.leader(ego_id, options_.leader_range_m);
  EgoSample sample{time_s, ego.speed_mps, std::nullopt, std::nullopt, false};
  if (leader) {
    sample.leader_gap_m = leader->gap_m;
    sample.leader_speed_mps = simulator.vehicle_state(leader->id).speed_mps;
  }
  const std::vector<std::string> colliding = simulator.colliding_ids();
  sample.colliding = std::find(colliding.begin(), colliding.end(), ego_id) != colliding.end();
  report_.series.push_back(sample);
  if (leader && (!last_leader_ || *last_leader_ != leader->id))
    report_.cut_ins.push_back({time_s, leader->id, leader->gap_m});  // a candidate: kept if it had changed lanes
  last_leader_ = leader ? std::optional(leader->id) : std::nullopt;

  const GapOpeningDecision decision = options_.gap.decision == GapDecision::yield
                                          ? yield_.decide(ego, neighbours, time_s)
                                          : decide_gap_opening(ego, neighbours, options_.gap);
  const bool was_intervening = controller_.intervening();
  controller_.apply(simulator, ego_id, decision);
  if (controller_.intervening() && !was_intervening)
    report_.interventions.push_back({time_s, decision.cause_id, decision.cut_in_probability, false});
}

EgoRunReport EgoRun::finish(double run_end_s, double step_s) && {
  if (!report_.arrived_s && !report_.series.empty() && report_.series.back().t_s < run_end_s - 1.5 * step_s)
    report_.arrived_s = report_.series.back().t_s + step_s;
  report_.steps_intervening = controller_.steps_intervening();
  report_.lane_changes = std::move(lane_changes_).finish();
  const LaneChangeTimeline& changes = report_.lane_changes;
  // A new leader is a cut-in when it is close enough to matter (within the gap opening's range) and finished a lane
  // change at most 1 s before (or is still in one).
  std::erase_if(report_.cut_ins, [&](const CutIn& c) {
    return c.gap_m > options_.gap.max_gap_ahead_m || !changes.changes_lanes(c.vehicle_id, c.t_s - 1.0, c.t_s);
  });
  constexpr double conflict_slack_s = 2.0;  // the cut-in is seen when the lane id flips, after the move began
  for (Intervention& i : report_.interventions) {
    i.cause_changed_lanes = changes.changes_lanes(i.cause_id, i.start_s, i.start_s + options_.gap.horizon_s);
    i.cause_cut_in = std::any_of(report_.cut_ins.begin(), report_.cut_ins.end(), [&](const CutIn& c) {
      return c.vehicle_id == i.cause_id && c.t_s >= i.start_s - 1e-9 &&
             c.t_s <= i.start_s + options_.gap.horizon_s + conflict_slack_s + 1e-9;
    });
  }
  std::vector<double> cut_in_times_s;
  for (const CutIn& c : report_.cut_ins) cut_in_times_s.push_back(c.t_s);
  report_.metrics = compute_ego_metrics(report_.series, report_.arrived_s, cut_in_times_s, options_.metrics);
  return std::move(report_);
}

std::size_t unnecessary_interventions(const std::vector<Intervention>& interventions) {
  return static_cast<std::size_t>(
      std::count_if(interventions.begin(), interventions.end(), [](const Intervention& i) { return !i.cause_cut_in; }));
}

std::string format_ego_report_json(const EgoRunReport& report) {
  const auto optional_number = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  nlohmann::json j;
  j["ego_id"] = report.ego_id;
  j["policy"] = std::string(to_string(report.policy));
  j["parameters"] = {{"cut_in_threshold", report.gap.cut_in_threshold},   {"horizon_s", report.gap.horizon_s},
                     {"target_time_gap_s", report.gap.target_time_gap_s}, {"max_decel_mps2", report.gap.max_decel_mps2},
                     {"max_gap_ahead_m", report.gap.max_gap_ahead_m},     {"max_behind_m", report.gap.max_behind_m}};
  // Written only for the issue #21 decision, so that the default ego.json stays as it was.
  if (report.gap.decision != GapDecision::open)
    j["parameters"]["decision"] = std::string(to_string(report.gap.decision));
  j["oracle_degradation"] = {{"delay_s", report.degradation.delay_s},
                             {"miss_share", report.degradation.miss_share},
                             {"false_alarms_per_change", report.degradation.false_alarms_per_change},
                             {"seed", report.degradation.seed}};
  j["first_seen_s"] = optional_number(report.first_seen_s);
  j["arrived_s"] = optional_number(report.arrived_s);
  const EgoMetrics& m = report.metrics;
  j["metrics"] = {{"hard_braking_events", m.hard_braking_events},
                  {"hard_braking_at_cut_ins", m.hard_braking_at_cut_ins},
                  {"strongest_deceleration_mps2", m.strongest_deceleration_mps2},
                  {"min_time_gap_s", optional_number(m.min_time_gap_s)},
                  {"min_time_gap_after_cut_in_s", optional_number(m.min_time_gap_after_cut_in_s)},
                  {"cut_ins", report.cut_ins.size()},
                  {"interventions", report.interventions.size()},
                  {"time_below_1s_gap_s", m.time_below_short_gap_s},
                  {"time_below_1s_gap_after_cut_in_s", m.time_below_short_gap_after_cut_in_s},
                  {"travel_time_s", optional_number(m.travel_time_s)},
                  {"samples", m.samples},
                  {"collisions", m.collisions},
                  {"min_ttc_s", optional_number(m.min_ttc_s)},
                  {"time_below_ttc_s", m.time_below_ttc_s},
                  {"ttc_conflicts", m.ttc_conflicts},
                  {"max_accel_mps2", m.max_accel_mps2},
                  {"max_abs_jerk_mps3", m.max_abs_jerk_mps3},
                  {"time_uncomfortable_s", m.time_uncomfortable_s},
                  {"unnecessary_interventions", unnecessary_interventions(report.interventions)}};
  j["metric_parameters"] = {{"hard_braking_mps2", report.metric_params.hard_braking_mps2},
                            {"ttc_threshold_s", report.metric_params.ttc_threshold_s},
                            {"comfort_max_accel_mps2", report.metric_params.comfort_max_accel_mps2},
                            {"comfort_max_decel_mps2", report.metric_params.comfort_max_decel_mps2},
                            {"comfort_max_jerk_mps3", report.metric_params.comfort_max_jerk_mps3},
                            {"comfort_window_s", report.metric_params.comfort_window_s}};
  j["steps_intervening"] = report.steps_intervening;
  nlohmann::json interventions = nlohmann::json::array();
  for (const Intervention& i : report.interventions)
    interventions.push_back({{"start_s", i.start_s},
                             {"cause", i.cause_id},
                             {"p", i.cut_in_probability},
                             {"cause_changed_lanes", i.cause_changed_lanes},
                             {"cause_cut_in", i.cause_cut_in}});
  j["interventions"] = interventions;
  nlohmann::json cut_ins = nlohmann::json::array();
  for (const CutIn& c : report.cut_ins)
    cut_ins.push_back({{"t_s", c.t_s}, {"vehicle", c.vehicle_id}, {"gap_m", c.gap_m}});
  j["cut_ins"] = cut_ins;
  return j.dump(2) + "\n";
}

void write_ego_outputs(const EgoRunReport& report, const std::filesystem::path& dir) {
  std::string series = "T_S,SPEED_MPS,LEADER_GAP_M\n";
  for (const EgoSample& s : report.series)
    series += s.leader_gap_m ? fmt::format("{:.1f},{:.4f},{:.3f}\n", s.t_s, s.speed_mps, *s.leader_gap_m)
                             : fmt::format("{:.1f},{:.4f},\n", s.t_s, s.speed_mps);
  write_file_atomically(dir / "ego.json", format_ego_report_json(report));
  write_file_atomically(dir / "ego_series.csv", series);
  write_file_atomically(dir / "lane_changes.csv", format_lane_changes_csv(report.lane_changes));
}

}  // namespace actseq::replay
