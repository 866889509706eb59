#include "actseq/labeler/labeler.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

#include "actseq/core/error.hpp"

namespace actseq::labeler {

namespace {

std::optional<NotLabelable> sample_problem(const data::Track& track, const TrackParams& params) {
  using enum NotLabelableReason;
  const auto& s = track.samples;
  if (static_cast<int>(s.size()) < params.min_samples)
    return NotLabelable{too_few_samples, fmt::format("too few samples ({} < {})", s.size(), params.min_samples)};
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!std::isfinite(s[i].t_s) || !std::isfinite(s[i].x_m) || !std::isfinite(s[i].y_m))
      return NotLabelable{non_finite_value, fmt::format("non-finite value at sample {} (t={}, x={}, y={})", i, s[i].t_s,
                                                        s[i].x_m, s[i].y_m)};
    if (i > 0 && !(s[i].t_s > s[i - 1].t_s))
      return NotLabelable{
          timestamps_not_increasing,
          fmt::format("timestamps do not increase at sample {} ({} after {})", i, s[i].t_s, s[i - 1].t_s)};
    if (i > 0 && s[i].t_s - s[i - 1].t_s > params.max_gap_s)
      return NotLabelable{gap_too_long,
                          fmt::format("gap too long: {:g} s between samples {} and {} (t={} and {}; "
                                      "track.max_gap_s is {:g} s)",
                                      s[i].t_s - s[i - 1].t_s, i - 1, i, s[i - 1].t_s, s[i].t_s, params.max_gap_s)};
  }
  if (track.duration_s() < params.min_duration_s)
    return NotLabelable{too_short,
                        fmt::format("too short ({:.2f} s < {:g} s)", track.duration_s(), params.min_duration_s)};
  return std::nullopt;
}

void reject(TrackLabels& out, NotLabelable why) {
  out.reason = why.reason;
  out.reason_detail = std::move(why.detail);
}

}  // namespace

TrackLabels label_track(const map::LaneGraph& graph, const data::Track& track, const LabelerParams& params) {
  return label_track(graph, track, params, LateralHeadingEmission(params.lanes), GraphTransitionModel(params.lanes));
}

TrackLabels label_track(const map::LaneGraph& graph, const data::Track& track, const LabelerParams& params,
                        const EmissionModel& emission, const TransitionModel& transitions) {
  TrackLabels out;
  out.track_id = track.id;
  out.type = track.type;
  if (auto problem = sample_problem(track, params.track)) {
    reject(out, std::move(*problem));
    return out;
  }
  const std::vector<KinematicState> states = smooth_track(track.samples, params.smoother);
  out.steps.resize(states.size());
  for (std::size_t k = 0; k < states.size(); ++k) out.steps[k].state = states[k];

  auto assigned = assign_lanes(graph, states, params.lanes, emission, transitions);
  if (auto* failure = std::get_if<NotLabelable>(&assigned)) {
    reject(out, std::move(*failure));
    return out;
  }
  const LanePath& path = std::get<LanePath>(assigned);
  for (std::size_t k = 0; k < states.size(); ++k) {
    out.steps[k].lane = path.lanes[k];
    out.steps[k].confidence = path.confidence[k];
    out.hmm_states += path.candidates[k];
    out.max_hmm_states = std::max<std::size_t>(out.max_hmm_states, path.candidates[k]);
  }
  auto extracted = extract_actions(graph, track.samples, states, path, params);
  if (auto* failure = std::get_if<NotLabelable>(&extracted)) {
    reject(out, std::move(*failure));
    return out;
  }
  auto& actions = std::get<ExtractedActions>(extracted);
  for (std::size_t k = 0; k < states.size(); ++k) out.steps[k].action = actions.actions[k];
  out.ordered = data::ordered_sequence(actions.actions);
  out.lane_changes = std::move(actions.lane_changes);
  out.labelable = true;
  return out;
}

std::vector<std::size_t> select_tracks(const data::Scene& scene, const LabelerParams& params, AgentSelection agents) {
  std::vector<std::size_t> selected;
  if (agents == AgentSelection::focal) {
    const auto focal = scene.focal();
    if (!focal) throw InputError(scene.source, std::nullopt, "no AGENT track to label (use --agents all)");
    selected.push_back(focal->value());
  } else {
    for (std::size_t i = 0; i < scene.tracks.size(); ++i) {
      const data::Track& track = scene.tracks[i];
      if (track.samples.size() >= 2 && track.duration_s() >= params.track.min_duration_s) selected.push_back(i);
    }
  }
  return selected;
}

std::vector<TrackLabels> label_scene(const map::LaneGraph& graph, const data::Scene& scene, const LabelerParams& params,
                                     AgentSelection agents, unsigned threads) {
  std::vector<const data::Track*> selected;
  for (std::size_t i : select_tracks(scene, params, agents)) selected.push_back(&scene.tracks[i]);
  std::vector<TrackLabels> out(selected.size());
  const auto work = [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, selected.size()), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) out[i] = label_track(graph, *selected[i], params);
    });
  };
  if (threads == 0) {
    work();
  } else {
    tbb::task_arena arena(static_cast<int>(threads));
    arena.execute(work);
  }
  return out;
}

}  // namespace actseq::labeler
