// The open-loop companions: alarm lead time against false alarms per class, flicker, the hysteresis filter.
#include "actseq/replay/open_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "actseq/core/error.hpp"
#include "actseq/predictor/ordered_sequences.hpp"

namespace actseq::replay {

namespace {

using data::Action;

constexpr double kStep_s = 0.1;  // future step k of a prediction made at t0 is at t0 + k x 0.1 s
constexpr double kHorizon_s = static_cast<double>(kReplayFutureSteps) * kStep_s;
constexpr double kTimeTolerance_s = 1e-6;
constexpr std::array<Action, 4> kManeuvers = {Action::turn_left, Action::turn_right, Action::change_left,
                                              Action::change_right};

long long step_number(double t_s) { return std::llround(t_s / kStep_s); }

// A scored prediction with what the rules read of it.
struct Scored {
  const OnlinePrediction* prediction = nullptr;
  std::size_t run = 0;                                // index of its vehicle's run, over all vehicles
  std::array<float, data::action_count> peak{};       // p_a over the horizon
  std::array<bool, data::action_count> in_horizon{};  // the truth has class a at some step of the horizon
  Action most_likely = Action::cruise;
};

// One vehicle's scored predictions in time order, and its truth.
struct VehicleSeries {
  const std::map<long long, Action>* truth = nullptr;
  std::vector<Scored> predictions;
};

Action first_maneuver_of_top_sequence(const OnlinePrediction& p) {
  std::vector<float> flat;
  flat.reserve(kReplayFutureSteps * data::action_count);
  for (const auto& row : p.probabilities) flat.insert(flat.end(), row.begin(), row.end());
  const std::vector<predictor::ScoredSequence> best = predictor::most_likely_sequences(flat, 1);
  for (const Action a : best.front().actions)
    if (a != Action::cruise) return a;
  return Action::cruise;
}

std::optional<double> median(std::vector<double> values) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// An alarm rule: plain threshold (off == on) or hysteresis (off < on).
struct AlarmRule {
  double on = 0.5;
  double off = 0.5;
  bool next(bool was_on, float p) const { return was_on ? p >= off : p >= on; }
};

AlarmScore score_rule(const std::vector<VehicleSeries>& vehicles, Action action, AlarmRule rule, double vehicle_s) {
  AlarmScore out;
  out.on = rule.on;
  const auto a = static_cast<std::size_t>(action);
  std::vector<double> leads;
  std::size_t toggles = 0;
  for (const VehicleSeries& v : vehicles) {
    // The alarm state after each prediction, causal within each run.
    std::vector<bool> alarm(v.predictions.size(), false);
    bool episode_open = false;
    bool episode_true = false;
    for (std::size_t i = 0; i < v.predictions.size(); ++i) {
      const Scored& s = v.predictions[i];
      const bool continues = i > 0 && v.predictions[i - 1].run == s.run;
      const bool was_on = continues && alarm[i - 1];
      alarm[i] = rule.next(was_on, s.peak[a]);
      if (continues && alarm[i] != was_on) ++toggles;
      if (episode_open && !(continues && alarm[i])) {  // the previous episode ended before this prediction
        ++out.alarms;
        if (!episode_true) ++out.false_alarms;
        episode_open = false;
      }
      if (alarm[i]) {
        if (!episode_open) episode_true = false;
        episode_open = true;
        episode_true = episode_true || s.in_horizon[a];
      }
    }
    if (episode_open) {
      ++out.alarms;
      if (!episode_true) ++out.false_alarms;
    }
    // Events: starts of class-a runs in the truth, with a prediction in the 3 s before.
    std::optional<Action> previous;
    long long previous_step = 0;
    for (const auto& [step, truth_action] : *v.truth) {
      const bool starts = truth_action == action && (!previous || *previous != action || step != previous_step + 1);
      previous = truth_action;
      previous_step = step;
      if (!starts) continue;
      const double start_s = static_cast<double>(step) * kStep_s;
      bool observed = false;
      for (std::size_t i = 0; i < v.predictions.size(); ++i) {
        const double t0 = v.predictions[i].prediction->made_at_s;
        if (t0 >= start_s - kTimeTolerance_s || t0 < start_s - kHorizon_s - kTimeTolerance_s) continue;
        observed = true;
        if (alarm[i]) {
          leads.push_back(start_s - t0);
          break;  // the earliest: predictions are in time order
        }
      }
      if (observed) ++out.events;
    }
  }
  out.detected = leads.size();
  out.median_lead_s = median(leads);
  if (!leads.empty())
    out.mean_lead_s = std::accumulate(leads.begin(), leads.end(), 0.0) / static_cast<double>(leads.size());
  out.false_alarms_per_vehicle_hour = vehicle_s > 0 ? static_cast<double>(out.false_alarms) * 3600.0 / vehicle_s : 0;
  out.toggles_per_vehicle_s = vehicle_s > 0 ? static_cast<double>(toggles) / vehicle_s : 0;
  return out;
}

}  // namespace

void HysteresisThresholds::validate() const {
  if (!(std::isfinite(on) && std::isfinite(off) && off > 0 && off <= on && on <= 1))
    throw ConfigError(fmt::format("--hysteresis {},{}: need 0 < off <= on <= 1 (ON,OFF)", on, off));
}

std::vector<double> OpenLoopParams::default_thresholds() {
  std::vector<double> out;
  for (int k = 1; k <= 19; ++k) out.push_back(static_cast<double>(k) / 20.0);  // 0.35, not 0.35000000000000003
  return out;
}

void OpenLoopParams::validate() const {
  hysteresis.validate();
  if (!(std::isfinite(period_s) && period_s > 0))
    throw ConfigError(fmt::format("open loop: the prediction period {} s is not > 0", period_s));
  for (const double t : thresholds)
    if (!(std::isfinite(t) && t > 0 && t <= 1))
      throw ConfigError(fmt::format("open loop: threshold {} is not in (0, 1]", t));
}

TruthActions truth_actions(const sim::GroundTruth& truth) {
  TruthActions out;
  for (const sim::VehicleTruth& v : truth.vehicles) {
    if (!v.labelable()) continue;
    auto& steps = out[v.id];
    for (const sim::TruthSample& s : v.samples)
      if (s.action) steps.emplace(step_number(s.t_s), *s.action);
  }
  return out;
}

OpenLoopScores score_open_loop(std::span<const OnlinePrediction> predictions, const TruthActions& truth,
                               const OpenLoopParams& params) {
  params.validate();
  OpenLoopScores out;
  out.period_s = params.period_s;
  out.hysteresis = params.hysteresis;
  // Per vehicle in order of first prediction (deterministic), its predictions in round order.
  std::vector<VehicleSeries> vehicles;
  std::unordered_map<std::string, std::size_t> index;
  for (const OnlinePrediction& p : predictions) {
    const auto found = truth.find(p.vehicle_id);
    if (found == truth.end()) continue;
    auto [it, inserted] = index.try_emplace(p.vehicle_id, vehicles.size());
    if (inserted) vehicles.push_back({&found->second, {}});
    Scored s;
    s.prediction = &p;
    for (std::size_t a = 0; a < data::action_count; ++a) s.peak[a] = p.max_probability(data::all_actions[a]);
    const long long t0 = step_number(p.made_at_s);
    for (std::size_t k = 1; k <= kReplayFutureSteps; ++k) {
      const auto step = found->second.find(t0 + static_cast<long long>(k));
      if (step != found->second.end()) s.in_horizon[static_cast<std::size_t>(step->second)] = true;
    }
    s.most_likely = first_maneuver_of_top_sequence(p);
    vehicles[it->second].predictions.push_back(s);
  }
  const double max_gap_s = 1.5 * params.period_s;
  for (VehicleSeries& v : vehicles)
    for (std::size_t i = 0; i < v.predictions.size(); ++i) {
      Scored& s = v.predictions[i];
      const bool continues =
          i > 0 && s.prediction->made_at_s - v.predictions[i - 1].prediction->made_at_s <= max_gap_s + kTimeTolerance_s;
      if (!continues) ++out.runs;
      s.run = out.runs;
      if (continues && s.most_likely != v.predictions[i - 1].most_likely) ++out.most_likely_changes;
      ++out.predictions;
    }
  out.vehicle_s = static_cast<double>(out.predictions) * params.period_s;
  out.flicker_per_vehicle_s = out.vehicle_s > 0 ? static_cast<double>(out.most_likely_changes) / out.vehicle_s : 0;
  const HysteresisThresholds& h = params.hysteresis;
  for (const Action action : kManeuvers) {
    ClassOpenLoop c;
    c.action = action;
    for (const double t : params.thresholds) c.sweep.push_back(score_rule(vehicles, action, {t, t}, out.vehicle_s));
    c.at_on = score_rule(vehicles, action, {h.on, h.on}, out.vehicle_s);
    c.at_off = score_rule(vehicles, action, {h.off, h.off}, out.vehicle_s);
    c.hysteresis = score_rule(vehicles, action, {h.on, h.off}, out.vehicle_s);
    c.hysteresis.off = h.off;
    out.classes.push_back(std::move(c));
  }
  return out;
}

}  // namespace actseq::replay
