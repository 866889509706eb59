#include "actseq/labeler/labeler.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <span>

#include "actseq/core/error.hpp"
#include "actseq/labeler/lane_models.hpp"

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

// Lanes and actions of the steps [first, first + states.size()) of `out`, from the part of the track that these
// samples and smoothed states are; the reason when the part is not labelable (its lanes stay as a diagnostic).
std::optional<NotLabelable> label_part(const map::LaneGraph& graph, std::span<const data::TrackSample> samples,
                                       std::span<const KinematicState> states, std::size_t first,
                                       const LabelerParams& params, const EmissionModel& emission,
                                       const TransitionModel& transitions, TrackLabels& out) {
  auto assigned = assign_lanes(graph, states, params.lanes, emission, transitions);
  if (auto* failure = std::get_if<NotLabelable>(&assigned)) return std::move(*failure);
  const LanePath& path = std::get<LanePath>(assigned);
  for (std::size_t k = 0; k < states.size(); ++k) {
    out.steps[first + k].lane = path.lanes[k];
    out.steps[first + k].confidence = path.confidence[k];
    out.hmm_states += path.candidates[k];
    out.max_hmm_states = std::max<std::size_t>(out.max_hmm_states, path.candidates[k]);
  }
  auto extracted = extract_actions(graph, samples, states, path, params);
  if (auto* failure = std::get_if<NotLabelable>(&extracted)) return std::move(*failure);
  auto& actions = std::get<ExtractedActions>(extracted);
  for (std::size_t k = 0; k < states.size(); ++k) out.steps[first + k].action = actions.actions[k];
  out.ordered = data::ordered_sequence(actions.actions);
  out.lane_changes = std::move(actions.lane_changes);
  for (LaneChange& change : out.lane_changes)
    if (change.switch_step) *change.switch_step += first;  // the part's step index -> the track's
  return std::nullopt;
}

// The steps [first, end) left when the runs of steps off the map (no lane within lanes.candidate_radius_m of the
// lane query point, as assign_lanes sees them) at the track's start and end that are longer than
// lanes.max_off_map_steps are cut; shorter runs there stay, bridged as anywhere else. nullopt when neither end has
// such a run (the track leaves the map in its middle) or no step is on the map.
struct OnMapPart {
  std::size_t first = 0, end = 0;
};
std::optional<OnMapPart> on_map_part(const map::LaneGraph& graph, std::span<const KinematicState> states,
                                     const LaneAssignmentParams& params) {
  const std::vector<geometry::Point> query = lane_query_points(states, params);
  std::vector<map::LaneIndex> near;
  const auto on_map = [&](std::size_t k) {
    graph.lanes_within(query[k], params.candidate_radius_m, near);
    return !near.empty();
  };
  std::size_t first = 0;
  while (first < states.size() && !on_map(first)) ++first;
  if (first == states.size()) return std::nullopt;
  std::size_t end = states.size();
  while (!on_map(end - 1)) --end;  // stops at `first` at the latest
  const auto max_run = static_cast<std::size_t>(params.max_off_map_steps);
  const OnMapPart part{first > max_run ? first : 0, states.size() - end > max_run ? end : states.size()};
  if (part.first == 0 && part.end == states.size()) return std::nullopt;
  return part;
}

std::string map_cut_detail(const MapCut& cut, std::span<const KinematicState> states, double radius_m) {
  std::string ends;
  if (cut.cut_at_start > 0) ends = fmt::format("{} steps at the start", cut.cut_at_start);
  if (cut.cut_at_end > 0) ends += fmt::format("{}{} steps at the end", ends.empty() ? "" : " and ", cut.cut_at_end);
  return fmt::format(
      "labelled the part on the map, steps {}-{} of {} (t={:.2f}-{:.2f} s); cut {} (no lane within "
      "{:g} m)",
      cut.first_step, cut.end_step - 1, states.size(), states[cut.first_step].t_s, states[cut.end_step - 1].t_s, ends,
      radius_m);
}

// Labels the part of the track on the map (track.label_on_map_part); the reason when it is not labelable.
std::optional<NotLabelable> label_on_map_part(const map::LaneGraph& graph, const data::Track& track,
                                              std::span<const KinematicState> states, const OnMapPart& part,
                                              const LabelerParams& params, const EmissionModel& emission,
                                              const TransitionModel& transitions, TrackLabels& out) {
  const std::size_t count = part.end - part.first;
  const double duration_s = states[part.end - 1].t_s - states[part.first].t_s;
  const auto where = [&] {
    return fmt::format("the part on the map (steps {}-{} of {})", part.first, part.end - 1, states.size());
  };
  const bool too_few = static_cast<int>(count) < params.track.min_samples;
  if (too_few || duration_s < params.track.min_duration_s)
    return NotLabelable{
        NotLabelableReason::off_map,
        fmt::format("off the map: no lane within {:g} m at the start or end, and {} {}",
                    params.lanes.candidate_radius_m, where(),
                    too_few ? fmt::format("has {} samples (< track.min_samples {})", count, params.track.min_samples)
                            : fmt::format("lasts {:.2f} s (< track.min_duration_s {:g} s)", duration_s,
                                          params.track.min_duration_s))};
  if (auto failure = label_part(graph, std::span(track.samples).subspan(part.first, count),
                                states.subspan(part.first, count), part.first, params, emission, transitions, out)) {
    failure->detail += fmt::format("; while labelling {}", where());
    return failure;
  }
  MapCut cut{part.first, part.end, part.first, states.size() - part.end, {}};
  cut.detail = map_cut_detail(cut, states, params.lanes.candidate_radius_m);
  out.map_cut = std::move(cut);
  return std::nullopt;
}

}  // namespace

bool every_step_labelled(const TrackLabels& labels) {
  return labels.labelable && std::all_of(labels.steps.begin(), labels.steps.end(),
                                         [](const LabeledStep& s) { return s.action.has_value(); });
}

TrackLabels label_track(const map::LaneGraph& graph, const data::Track& track, const LabelerParams& params) {
  const LaneModels models = make_lane_models(params.lanes);
  return label_track(graph, track, params, *models.emission, *models.transitions);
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
  // The whole track is smoothed even when only its part on the map is labelled: the samples off the map are real
  // measurements, and the part's states at the cut rest on both sides, as if the map went on.
  const std::vector<KinematicState> states = smooth_track(track.samples, params.smoother);
  out.steps.resize(states.size());
  for (std::size_t k = 0; k < states.size(); ++k) out.steps[k].state = states[k];

  std::optional<NotLabelable> failure = label_part(graph, track.samples, states, 0, params, emission, transitions, out);
  if (failure && failure->reason == NotLabelableReason::off_map && params.track.label_on_map_part) {
    if (const auto part = on_map_part(graph, states, params.lanes))
      failure = label_on_map_part(graph, track, states, *part, params, emission, transitions, out);
  }
  if (failure) {
    reject(out, std::move(*failure));
    return out;
  }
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
