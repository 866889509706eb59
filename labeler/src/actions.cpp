#include "actseq/labeler/actions.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "actseq/labeler/lateral_fit.hpp"

namespace actseq::labeler {

namespace {

data::Action change_action(int side) { return side > 0 ? data::Action::change_left : data::Action::change_right; }

// Everything the lane-change rules look at, per step.
struct Lateral {
  std::vector<double> t;           // sample time
  std::vector<double> midpoint;    // middle of the interval from the previous sample (labels are per interval)
  std::vector<double> raw_offset;  // raw position's signed offset from the step's lane
  std::vector<double> smooth_offset;
  std::vector<double> smooth_lateral_speed;  // smoothed velocity across the step's lane, positive to the left
  std::vector<double> yaw_lever;             // half length / speed (LateralFitProblem), faded out at low speed
};

// A lane change is timed by its lateral move, which the fit models as the front's: the tracked centre lags the
// front's move by the yaw (actions.yaw_lag_half_length_m, SUMO's kinematics: its centre starts and stops with the
// front but moves slower in the first half), modelled with this lever. At low speed a car's heading says little (and
// SUMO moves queued cars sideways without turning them), so the lever fades out with direction_weight.
Lateral lateral_offsets(const map::LaneGraph& graph, std::span<const data::TrackSample> samples,
                        std::span<const KinematicState> states, const LanePath& path, const LabelerParams& params) {
  const std::size_t n = states.size();
  Lateral l;
  l.t.resize(n);
  l.midpoint.resize(n);
  l.raw_offset.resize(n);
  l.smooth_offset.resize(n);
  l.smooth_lateral_speed.resize(n);
  l.yaw_lever.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    l.t[k] = states[k].t_s;
    const double dt = k > 0 ? states[k].t_s - states[k - 1].t_s : (n > 1 ? states[1].t_s - states[0].t_s : 0.0);
    l.midpoint[k] = states[k].t_s - 0.5 * dt;
    l.raw_offset[k] = graph.project(path.lanes[k], geometry::Point(samples[k].x_m, samples[k].y_m)).d_m;
    const geometry::Projection smooth = graph.project(path.lanes[k], states[k].position);
    l.smooth_offset[k] = smooth.d_m;
    l.smooth_lateral_speed[k] =
        -states[k].velocity.x() * std::sin(smooth.heading_rad) + states[k].velocity.y() * std::cos(smooth.heading_rad);
    const double speed = states[k].speed_mps();
    l.yaw_lever[k] =
        speed > 0 ? direction_weight(speed, params.lanes) * params.actions.yaw_lag_half_length_m / speed : 0.0;
  }
  return l;
}

// Lateral position of lane `other`'s centre in the frame of `own` at p (positive: to the left).
double level_of(const map::LaneGraph& graph, map::LaneIndex own, map::LaneIndex other, const geometry::Point& p,
                int side) {
  const double level = graph.project(own, p).d_m - graph.project(other, p).d_m;
  if (side * level > 0.5) return level;
  // Degenerate geometry (lanes that overlap here): half the two widths, on the named side.
  return side * 0.5 * (graph.lane(own).width_m + graph.lane(other).width_m);
}

double mean_of(const std::vector<double>& v, std::size_t lo, std::size_t hi) {
  double sum = 0;
  for (std::size_t k = lo; k < hi; ++k) sum += v[k];
  return hi > lo ? sum / static_cast<double>(hi - lo) : 0.0;
}

// Indices [lo, hi) of the steps within `margin_s` of [t0, t1].
std::pair<std::size_t, std::size_t> steps_near(const std::vector<double>& t, std::size_t lo, std::size_t hi, double t0,
                                               double t1, double margin_s) {
  while (lo < hi && t[lo] < t0 - margin_s) ++lo;
  while (hi > lo && t[hi - 1] > t1 + margin_s) --hi;
  return {lo, hi};
}

// Evidence that a lane change cut by the track's start or end leaves (or reaches) the lane, not in-lane drift: the
// part of the fitted move inside the steps [lo, hi) covers actions.partial_min_share of the distance between the
// lane centres, or partial_bend_min_share where the lane bends towards the offset's side (corner cutting).
bool leaves_the_lane(const map::LaneGraph& graph, std::span<const KinematicState> states, const LanePath& path,
                     const Lateral& l, std::size_t lo, std::size_t hi, const LateralFit& fit, bool arrival, int side,
                     double lane_distance_m, const ActionParams& a) {
  const double t_in = arrival ? l.t[lo] : std::max(fit.start_s, l.t[lo]);
  const double t_out = arrival ? std::min(fit.end_s, l.t[hi - 1]) : l.t[hi - 1];
  const double covered_m =
      std::abs(fitted_offset(fit, a.lane_change_profile, t_out) - fitted_offset(fit, a.lane_change_profile, t_in));
  const auto step_at = [&](double t) {
    std::size_t k = lo;
    while (k + 1 < hi && l.t[k] < t) ++k;
    return k;
  };
  const auto lane_heading = [&](std::size_t k) { return graph.project(path.lanes[k], states[k].position).heading_rad; };
  const double bend_deg = side * geometry::wrap_angle(lane_heading(step_at(t_out)) - lane_heading(step_at(t_in))) *
                          180.0 / std::numbers::pi;
  const double share = bend_deg > a.partial_bend_min_deg ? a.partial_bend_min_share : a.partial_min_share;
  return covered_m >= share * lane_distance_m;
}

// A lane change cut by the start (arrival) or the end (departure) of the steps [lo, hi).
std::optional<LaneChange> partial_lane_change(const map::LaneGraph& graph, std::span<const KinematicState> states,
                                              const LanePath& path, const Lateral& l, std::size_t lo, std::size_t hi,
                                              bool arrival, const LabelerParams& params) {
  if (hi - lo < 3) return std::nullopt;
  const ActionParams& a = params.actions;
  const std::size_t edge = arrival ? lo : hi - 1;
  std::optional<LaneChange> best;
  for (int side : {1, -1}) {
    // Off the centre towards the neighbour, and moving away from it (arrival) or towards it (departure).
    if (side * l.smooth_offset[edge] < a.partial_min_offset_m) continue;
    const double towards_neighbour = side * l.smooth_lateral_speed[edge];
    if ((arrival ? -towards_neighbour : towards_neighbour) <= 0) continue;
    // The neighbour on that side of the nearest lane that has one, within the fit's reach of the edge (the edge
    // lane itself may have none: SUMO cars finish lane changes on internal lanes, which have no neighbours).
    std::optional<std::size_t> at;
    for (std::size_t i = 0; i < hi - lo && !at; ++i) {
      const std::size_t k = arrival ? lo + i : hi - 1 - i;
      if (std::abs(l.t[k] - l.t[edge]) > a.lane_change_max_duration_s) break;
      const map::Lane& lane = graph.lane(path.lanes[k]);
      if (side > 0 ? lane.left_neighbour.has_value() : lane.right_neighbour.has_value()) at = k;
    }
    if (!at) continue;
    const map::Lane& lane = graph.lane(path.lanes[*at]);
    const map::LaneIndex neighbour = side > 0 ? *lane.left_neighbour : *lane.right_neighbour;
    const double level = level_of(graph, lane.index, neighbour, states[*at].position, side);
    const std::span<const double> t(l.t.data() + lo, hi - lo), d(l.raw_offset.data() + lo, hi - lo);
    LateralFitProblem problem{t, d, mean_of(l.yaw_lever, lo, hi), 0.0, 0.0};
    const double t_first = l.t[lo], t_last = l.t[hi - 1];
    if (arrival) {
      problem.from_level_m = level;
      problem.start_min_s = t_first - a.lane_change_max_duration_s;
      problem.start_max_s = t_first;
      problem.end_min_s = t_first;
      problem.end_max_s = t_last;
    } else {
      problem.to_level_m = level;
      problem.start_min_s = t_first;
      problem.start_max_s = t_last;
      problem.end_min_s = t_last;
      problem.end_max_s = t_last + a.lane_change_max_duration_s;
    }
    const std::optional<LateralFit> fit = fit_lateral_move(problem, a, params.smoother.measurement_sigma_m);
    if (!fit) continue;
    const double gain = keep_lane_cost(d, 0.0, a, params.smoother.measurement_sigma_m) - fit->cost_nats;
    const double lateral_speed = std::abs(fit->to_m - fit->from_m) / (fit->end_s - fit->start_s);
    if (gain < a.partial_min_gain_nats || lateral_speed < a.min_lateral_speed_mps) continue;
    if (!leaves_the_lane(graph, states, path, l, lo, hi, *fit, arrival, side, std::abs(level), a)) continue;
    // Arriving from the neighbour on one side is a move towards the other side.
    const int direction = arrival ? -side : side;
    if (!best || gain > best->gain_nats) best = LaneChange{direction, std::nullopt, fit->start_s, fit->end_s, gain};
  }
  return best;
}

void label_extent(const Lateral& l, const LaneChange& change, std::size_t lo, std::size_t hi,
                  std::vector<data::Action>& actions) {
  for (std::size_t k = lo; k < hi; ++k)
    if (l.midpoint[k] > change.start_s && l.midpoint[k] < change.end_s) actions[k] = change_action(change.side);
}

// +1 left, -1 right, 0 for lanes that are no turn.
int turn_side(map::TurnDirection turn) {
  if (turn == map::TurnDirection::left) return 1;
  if (turn == map::TurnDirection::right) return -1;
  return 0;
}

// The step's lane was entered at its start from the lane before (not across from a neighbour).
bool entered_at_start(TransitionKind into) {
  using enum TransitionKind;
  return into == successor || into == successor_of_successor || into == successor_of_left_neighbour ||
         into == successor_of_right_neighbour;
}
// The lane of the step before was left at its end.
bool left_at_end(TransitionKind into_next) {
  using enum TransitionKind;
  return into_next == successor || into_next == successor_of_successor || into_next == left_neighbour_of_successor ||
         into_next == right_neighbour_of_successor;
}

// Heading change (radians, + = left) of a lane's centerline from arc length s0 to s1 (s0 <= s1). Each vertex's turn
// is spread evenly between the middles of its two segments, so the share of a corner that a point has covered grows
// with the point instead of jumping at the vertex (AV2 centerlines have only ~10 points).
double lane_heading_change(const map::Lane& lane, double s0, double s1) {
  const auto& line = lane.centerline;
  const auto& arc = lane.arc_length_m;
  double total = 0;
  for (std::size_t i = 1; i + 1 < line.size(); ++i) {
    const double from = 0.5 * (arc[i - 1] + arc[i]), to = 0.5 * (arc[i] + arc[i + 1]);
    const double overlap = std::min(s1, to) - std::max(s0, from);
    if (overlap <= 0 || to <= from) continue;
    const double turn =
        geometry::wrap_angle(geometry::heading(line[i], line[i + 1]) - geometry::heading(line[i - 1], line[i]));
    total += turn * overlap / (to - from);
  }
  return total;
}

// Evidence that the vehicle turned on the run [lo, hi) of steps on turn lanes of one side (ActionParams::
// turn_min_heading_deg): a whole turn lane covered, or the covered part of the lanes, or the vehicle's own yaw,
// turning that way by the threshold. A lane's covered part starts at its start where the path entered it from the
// lane before, else (the track's first step, or a lane entered from a neighbour) at the step's projection; likewise
// at its end. A run shorter than turn_min_run_m is backed by a whole turn lane, or by covered parts that turn by
// turn_short_run_min_share of the lanes' average over their length (not a straight head or tail) where the lanes'
// turns come from their shape (or turn_short_run_declared_turns), else it is backed.
bool turn_is_backed(const map::LaneGraph& graph, std::span<const KinematicState> states, const LanePath& path,
                    std::size_t lo, std::size_t hi, int side, const LabelerParams& params) {
  const double min_turn_rad = params.actions.turn_min_heading_deg * std::numbers::pi / 180.0;
  if (min_turn_rad == 0) return true;
  const std::size_t n = states.size();
  double run_m = 0;  // the smoothed path over the run's intervals
  for (std::size_t k = lo > 0 ? lo : lo + 1; k < hi; ++k) run_m += (states[k].position - states[k - 1].position).norm();
  // Too little of the lane to tell its straight ends from the turn by the threshold: the lanes' shape decides.
  const bool short_run = run_m < params.actions.turn_min_run_m;
  const double short_share = params.actions.turn_short_run_min_share;
  // The share rule reads the lanes' drawn shape: on turns the map declares (SUMO's coarse internal lanes) only when
  // asked to (ActionParams::turn_short_run_declared_turns says why).
  const bool shape_decides =
      short_share > 0 && (params.actions.turn_short_run_declared_turns ||
                          std::all_of(path.lanes.begin() + static_cast<std::ptrdiff_t>(lo),
                                      path.lanes.begin() + static_cast<std::ptrdiff_t>(hi),
                                      [&](map::LaneIndex i) { return graph.lane(i).turn_from_shape; }));
  if (short_run && !shape_decides) return true;
  double lane_turn_rad = 0;
  double average_turn_rad = 0;  // the lanes' total turn spread evenly over their length, over the covered parts
  for (std::size_t a = lo; a < hi;) {
    std::size_t b = a + 1;
    while (b < hi && path.lanes[b] == path.lanes[a]) ++b;
    const map::Lane& lane = graph.lane(path.lanes[a]);
    const bool from_start = a > 0 && entered_at_start(path.transitions[a]);
    const bool to_end = b < n && left_at_end(path.transitions[b]);
    if (from_start && to_end) return true;  // a whole turn lane, however short (few steps, little yaw)
    const double s_in = from_start ? 0.0 : graph.project(lane.index, states[a].position).s_m;
    const double s_out = to_end ? lane.length_m() : graph.project(lane.index, states[b - 1].position).s_m;
    if (s_out > s_in) {
      lane_turn_rad += lane_heading_change(lane, s_in, s_out);
      if (lane.length_m() > 0)
        average_turn_rad += lane_heading_change(lane, 0, lane.length_m()) * (s_out - s_in) / lane.length_m();
    }
    a = b;
  }
  // A short run on a straight head or tail turns by ~0 where the lanes' average says it should have turned.
  if (short_run) return side * lane_turn_rad >= short_share * side * average_turn_rad;
  if (side * lane_turn_rad >= min_turn_rad) return true;
  // The vehicle's yaw from the step before the run (its first label is for the interval from there) to the run's
  // last step, over the steps fast enough for the velocity's direction to be the heading: the unwrapped heading
  // averaged over up to kYawEndSteps steps at either end (a smoothed velocity is noisiest at a track's ends).
  constexpr std::size_t kYawEndSteps = 3;
  std::vector<double> headings;  // unwrapped, from the first fast step
  for (std::size_t k = lo > 0 ? lo - 1 : lo; k < hi; ++k) {
    if (states[k].speed_mps() < params.lanes.heading_full_speed_mps) continue;
    const double heading = std::atan2(states[k].velocity.y(), states[k].velocity.x());
    headings.push_back(headings.empty() ? heading : headings.back() + geometry::wrap_angle(heading - headings.back()));
  }
  const std::size_t m = std::min(kYawEndSteps, headings.size() / 2);
  if (m == 0) return false;
  double yaw_rad = 0;
  for (std::size_t i = 0; i < m; ++i)
    yaw_rad += (headings[headings.size() - 1 - i] - headings[i]) / static_cast<double>(m);
  return side * yaw_rad >= min_turn_rad;
}

}  // namespace

std::variant<ExtractedActions, NotLabelable> extract_actions(const map::LaneGraph& graph,
                                                             std::span<const data::TrackSample> samples,
                                                             std::span<const KinematicState> states,
                                                             const LanePath& path, const LabelerParams& params) {
  const std::size_t n = states.size();
  for (std::size_t k = 1; k < n; ++k)
    if (path.transitions[k] == TransitionKind::unconnected) {
      // With the connected fallback on, what the best connected path does (why it does not explain the track).
      const std::string connected =
          path.connected_fallback ? fmt::format("; {}", path.connected_fallback->detail) : std::string();
      return NotLabelable{NotLabelableReason::unconnected,
                          fmt::format("unconnected transition from lane {} to lane {} at t={:.2f} s (no edge in the "
                                      "lane graph: the paper's alpha){}",
                                      graph.lane(path.lanes[k - 1]).external_id, graph.lane(path.lanes[k]).external_id,
                                      states[k].t_s, connected)};
    }
  for (std::size_t k = 0; k < n; ++k)
    if (graph.lane(path.lanes[k]).turn == map::TurnDirection::uturn)
      return NotLabelable{NotLabelableReason::uturn, fmt::format("u-turn: lane {} at t={:.2f} s",
                                                                 graph.lane(path.lanes[k]).external_id, states[k].t_s)};
  // Wrong-way driving: predecessor links let a connected path run backwards along a lane chain.
  if (const auto against = first_stretch_against_lanes(path, states, params.lanes))
    return NotLabelable{
        NotLabelableReason::wrong_way,
        fmt::format("wrong way: no lane sequence in the direction of travel explains the track (the path drives "
                    "against lane {} for {:.1f} s from t={:.2f} s)",
                    graph.lane(path.lanes[against->first]).external_id,
                    states[against->last].t_s - states[against->first].t_s, states[against->first].t_s)};

  ExtractedActions out;
  out.actions.assign(n, data::Action::cruise);
  if (n >= 2) {
    const ActionParams& a = params.actions;
    const Lateral l = lateral_offsets(graph, samples, states, path, params);
    std::vector<std::size_t> switches;
    for (std::size_t k = 1; k < n; ++k)
      if (lane_change_side(path.transitions[k]) != 0) switches.push_back(k);

    // Lane changes with a switch: each fitted on the steps halfway to its neighbouring switches.
    for (std::size_t e = 0; e < switches.size(); ++e) {
      const std::size_t k = switches[e];
      const int side = lane_change_side(path.transitions[k]);
      const std::size_t segment_lo = e == 0 ? 0 : (switches[e - 1] + k) / 2;
      const std::size_t segment_hi = e + 1 == switches.size() ? n : (k + switches[e + 1]) / 2;
      const auto [lo, hi] = steps_near(l.t, segment_lo, segment_hi, l.t[k] - a.lane_change_max_duration_s,
                                       l.t[k - 1] + a.lane_change_max_duration_s, 0.0);
      const double level = level_of(graph, path.lanes[k - 1], path.lanes[k], states[k].position, side);
      std::vector<double> offset(l.raw_offset.begin() + static_cast<std::ptrdiff_t>(lo),
                                 l.raw_offset.begin() + static_cast<std::ptrdiff_t>(hi));
      for (std::size_t i = std::max(lo, k); i < hi; ++i) offset[i - lo] += level;  // into the old lane's frame
      LateralFitProblem problem{std::span<const double>(l.t.data() + lo, hi - lo), offset, mean_of(l.yaw_lever, lo, hi),
                                0.0, level};
      problem.start_min_s = l.t[k] - a.lane_change_max_duration_s;
      problem.start_max_s = l.t[k];
      problem.end_min_s = l.t[k - 1];
      problem.end_max_s = l.t[k - 1] + a.lane_change_max_duration_s;
      LaneChange change{side, k, l.t[k - 1], l.t[k], 0.0};
      if (const auto fit = fit_lateral_move(problem, a, params.smoother.measurement_sigma_m)) {
        change.start_s = fit->start_s;
        change.end_s = fit->end_s;
      }
      label_extent(l, change, segment_lo, segment_hi, out.actions);
      out.lane_changes.push_back(change);
    }

    // Lane changes cut by the track's start or end, on the steps no switch's lane change covers.
    std::size_t lead_end = n, trail_begin = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (out.actions[k] != data::Action::cruise) {
        lead_end = std::min(lead_end, k);
        trail_begin = k + 1;
      }
    if (switches.empty()) lead_end = n, trail_begin = 0;
    auto arrival = partial_lane_change(graph, states, path, l, 0, lead_end, true, params);
    auto departure = partial_lane_change(graph, states, path, l, trail_begin, n, false, params);
    if (arrival && departure && switches.empty() && departure->start_s < arrival->end_s) {
      if (arrival->gain_nats >= departure->gain_nats)
        departure.reset();
      else
        arrival.reset();
    }
    if (arrival) {
      label_extent(l, *arrival, 0, lead_end, out.actions);
      out.lane_changes.insert(out.lane_changes.begin(), *arrival);
    }
    if (departure) {
      label_extent(l, *departure, trail_begin, n, out.actions);
      out.lane_changes.push_back(*departure);
    }
  }

  // Turns from the lanes' turn annotation, where the vehicle's run on them backs a turn and no lane change is going on.
  for (std::size_t lo = 0; lo < n;) {
    const int side = turn_side(graph.lane(path.lanes[lo]).turn);
    std::size_t hi = lo + 1;
    while (hi < n && turn_side(graph.lane(path.lanes[hi]).turn) == side) ++hi;
    if (side != 0 && turn_is_backed(graph, states, path, lo, hi, side, params)) {
      for (std::size_t k = lo; k < hi; ++k)
        if (out.actions[k] == data::Action::cruise)
          out.actions[k] = side > 0 ? data::Action::turn_left : data::Action::turn_right;
    }
    lo = hi;
  }
  return out;
}

}  // namespace actseq::labeler
