// Scoring a replay: per-step truths of each prediction's future, then eval's AP and top-N, lead bands, anticipation.
#include "actseq/replay/replay_scoring.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "actseq/labeler/labeler.hpp"
#include "actseq/predictor/ordered_sequences.hpp"

namespace actseq::replay {

namespace {

using data::Action;

// Future step k (1-based) of a prediction made at t0 is at t0 + k * step.
constexpr double kStep_s = 0.1;
// A labeler label counts for a future time when its sample is this close (a dropped sample takes its neighbour's).
constexpr double kLabelReach_s = 0.15;

// Per vehicle: its action at each time it has one (SUMO truth: every step of a labelable vehicle; labeler: every
// recorded sample of a labelable track), keyed by step number round(t / step).
using ActionsByStep = std::map<long long, Action>;

long long step_number(double t_s) { return std::llround(t_s / kStep_s); }

std::unordered_map<std::string, ActionsByStep> sumo_actions(const sim::GroundTruth& truth) {
  std::unordered_map<std::string, ActionsByStep> out;
  for (const sim::VehicleTruth& v : truth.vehicles) {
    if (!v.labelable()) continue;
    ActionsByStep& steps = out[v.id];
    for (const sim::TruthSample& s : v.samples)
      if (s.action) steps.emplace(step_number(s.t_s), *s.action);
  }
  return out;
}

// The labeler's action at each step number covered by a labeled sample (nearest sample within kLabelReach_s).
std::unordered_map<std::string, ActionsByStep> labeler_actions(const data::Scene& recording,
                                                               const std::vector<labeler::TrackLabels>& labels) {
  std::unordered_map<std::string, ActionsByStep> out;
  std::unordered_map<std::string, const data::Track*> tracks;
  for (const data::Track& t : recording.tracks) tracks.emplace(t.id, &t);
  for (const labeler::TrackLabels& l : labels) {
    if (!l.labelable) continue;
    const data::Track& track = *tracks.at(l.track_id);
    ActionsByStep& steps = out[l.track_id];
    const long long first = step_number(track.samples.front().t_s);
    const long long last = step_number(track.samples.back().t_s);
    std::size_t k = 0;
    for (long long n = first; n <= last; ++n) {
      const double t = static_cast<double>(n) * kStep_s;
      while (k + 1 < track.samples.size() &&
             std::abs(track.samples[k + 1].t_s - t) <= std::abs(track.samples[k].t_s - t))
        ++k;
      if (std::abs(track.samples[k].t_s - t) > kLabelReach_s) continue;
      if (k < l.steps.size() && l.steps[k].action) steps.emplace(n, *l.steps[k].action);
    }
  }
  return out;
}

std::optional<Action> action_at(const ActionsByStep& steps, long long n) {
  const auto it = steps.find(n);
  if (it == steps.end()) return std::nullopt;
  return it->second;
}

ReplayTruthScores score_against(const std::vector<OnlinePrediction>& predictions,
                                const std::unordered_map<std::string, ActionsByStep>& truth) {
  ReplayTruthScores out;
  // (prediction, step) pairs as one-step rows: AP is over pairs, so rows of different lengths can be pooled.
  std::vector<float> all_values;
  std::vector<Action> all_truth;
  std::array<std::vector<float>, kLeadBands.size()> band_values;
  std::array<std::vector<Action>, kLeadBands.size()> band_truth;
  std::vector<eval::ActionSequence> sequence_truth;
  std::vector<std::vector<eval::ActionSequence>> ranked;
  for (const OnlinePrediction& p : predictions) {
    const auto found = truth.find(p.vehicle_id);
    if (found == truth.end()) {
      ++out.without_truth;
      continue;
    }
    const long long t0 = step_number(p.made_at_s);
    std::vector<Action> future;
    std::size_t scored = 0;
    for (std::size_t k = 1; k <= kReplayFutureSteps; ++k) {
      const std::optional<Action> a = action_at(found->second, t0 + static_cast<long long>(k));
      if (!a) continue;
      ++scored;
      future.push_back(*a);
      const auto& row = p.probabilities[k - 1];
      all_values.insert(all_values.end(), row.begin(), row.end());
      all_truth.push_back(*a);
      for (std::size_t b = 0; b < kLeadBands.size(); ++b) {
        if (k < kLeadBands[b].first_step || k > kLeadBands[b].last_step) continue;
        band_values[b].insert(band_values[b].end(), row.begin(), row.end());
        band_truth[b].push_back(*a);
      }
    }
    if (scored == 0) {
      ++out.past_end;
      continue;
    }
    ++out.predictions;
    out.missing_steps += kReplayFutureSteps - scored;
    if (scored < kReplayFutureSteps) continue;
    ++out.full_future;
    sequence_truth.push_back(data::ordered_sequence(future));
    std::vector<float> flat;
    flat.reserve(kReplayFutureSteps * data::action_count);
    for (const auto& row : p.probabilities) flat.insert(flat.end(), row.begin(), row.end());
    std::vector<eval::ActionSequence> best;
    for (const predictor::ScoredSequence& s : predictor::most_likely_sequences(flat, eval::kTopRanks))
      best.push_back(s.actions);
    ranked.push_back(std::move(best));
  }
  out.steps = eval::score_steps({all_values, 1}, all_truth);
  for (std::size_t b = 0; b < kLeadBands.size(); ++b)
    out.by_lead[b] = eval::score_steps({band_values[b], 1}, band_truth[b]);
  out.sequences = eval::score_sequences(sequence_truth, ranked);
  return out;
}

std::optional<double> median(std::vector<double> values) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

AnticipationSummary summarise(const std::vector<ManeuverEvent>& events, bool lane_changes) {
  AnticipationSummary out;
  std::vector<double> leads;
  for (const ManeuverEvent& e : events) {
    if (data::is_lane_change(e.action) != lane_changes) continue;
    ++out.events;
    if (!e.observed) continue;
    ++out.observed;
    if (!e.anticipation_s) continue;
    ++out.anticipated;
    leads.push_back(*e.anticipation_s);
  }
  out.median_s = median(std::move(leads));
  return out;
}

std::vector<ManeuverEvent> maneuver_events(const sim::GroundTruth& truth,
                                           const std::vector<OnlinePrediction>& predictions, double threshold) {
  std::unordered_map<std::string, std::vector<const OnlinePrediction*>> by_vehicle;  // in time order
  for (const OnlinePrediction& p : predictions) by_vehicle[p.vehicle_id].push_back(&p);
  const double horizon_s = static_cast<double>(kReplayFutureSteps) * kStep_s;
  std::vector<ManeuverEvent> events;
  for (const sim::VehicleTruth& v : truth.vehicles) {
    if (!v.labelable()) continue;
    std::optional<Action> previous;
    for (const sim::TruthSample& s : v.samples) {
      const std::optional<Action> a = s.action;
      const bool starts = a && *a != Action::cruise && (!previous || *previous != *a);
      previous = a;
      if (!starts) continue;
      ManeuverEvent e;
      e.vehicle_id = v.id;
      e.action = *a;
      e.start_s = s.t_s;
      const auto found = by_vehicle.find(v.id);
      if (found != by_vehicle.end())
        for (const OnlinePrediction* p : found->second) {
          // Strictly before the start, and near enough that the 3 s horizon reaches it.
          if (p->made_at_s >= e.start_s - 1e-6 || p->made_at_s < e.start_s - horizon_s - 1e-6) continue;
          e.observed = true;
          if (p->max_probability(e.action) >= threshold) {
            e.anticipation_s = e.start_s - p->made_at_s;
            break;  // the earliest: predictions are in time order
          }
        }
      events.push_back(std::move(e));
    }
  }
  return events;
}

}  // namespace

ReplayScores score_replay(const ReplayRecord& record, const map::LaneGraph& graph,
                          const labeler::LabelerParams& labeler_params, unsigned threads, double threshold) {
  ReplayScores out;
  out.threshold = threshold;
  out.sumo = score_against(record.predictions, sumo_actions(record.truth));
  const std::vector<labeler::TrackLabels> labels =
      labeler::label_scene(graph, record.recording, labeler_params, labeler::AgentSelection::all, threads);
  out.recording_tracks = record.recording.tracks.size();
  out.labelable_tracks = static_cast<std::size_t>(
      std::count_if(labels.begin(), labels.end(), [](const labeler::TrackLabels& l) { return l.labelable; }));
  out.labeler = score_against(record.predictions, labeler_actions(record.recording, labels));
  out.maneuvers = maneuver_events(record.truth, record.predictions, threshold);
  out.lane_changes = summarise(out.maneuvers, true);
  out.turns = summarise(out.maneuvers, false);
  return out;
}

}  // namespace actseq::replay
