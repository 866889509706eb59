#include "actseq/labeler/lane_assignment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "actseq/labeler/lane_models.hpp"

namespace actseq::labeler {

std::string_view to_string(TransitionKind kind) {
  switch (kind) {
    case TransitionKind::stay:
      return "stay";
    case TransitionKind::successor:
      return "successor";
    case TransitionKind::predecessor:
      return "predecessor";
    case TransitionKind::left_neighbour:
      return "left_neighbour";
    case TransitionKind::right_neighbour:
      return "right_neighbour";
    case TransitionKind::successor_of_successor:
      return "successor_of_successor";
    case TransitionKind::left_neighbour_of_successor:
      return "left_neighbour_of_successor";
    case TransitionKind::right_neighbour_of_successor:
      return "right_neighbour_of_successor";
    case TransitionKind::successor_of_left_neighbour:
      return "successor_of_left_neighbour";
    case TransitionKind::successor_of_right_neighbour:
      return "successor_of_right_neighbour";
    case TransitionKind::unconnected:
      return "unconnected";
  }
  return "?";
}

int lane_change_side(TransitionKind kind) {
  switch (kind) {
    case TransitionKind::left_neighbour:
    case TransitionKind::left_neighbour_of_successor:
    case TransitionKind::successor_of_left_neighbour:
      return 1;
    case TransitionKind::right_neighbour:
    case TransitionKind::right_neighbour_of_successor:
    case TransitionKind::successor_of_right_neighbour:
      return -1;
    default:
      return 0;
  }
}

GraphTransitionModel::GraphTransitionModel(const LaneAssignmentParams& params)
    : log_stay_(std::log(params.stay_weight)),
      log_successor_(std::log(params.successor_weight)),
      log_predecessor_(std::log(params.predecessor_weight)),
      log_neighbour_(std::log(params.neighbour_weight)),
      log_unconnected_(std::log(params.unconnected_weight)),
      allow_two_hops_(params.allow_two_hops) {}

TransitionOptions GraphTransitionModel::options(const map::LaneGraph& graph, map::LaneIndex from,
                                                map::LaneIndex to) const {
  TransitionOptions out;
  switch (graph.relation(from, to)) {
    case map::Relation::same:
      out.direct = {TransitionKind::stay, log_stay_, 0};
      return out;
    case map::Relation::successor:
      out.direct = {TransitionKind::successor, log_successor_, 0};
      return out;
    case map::Relation::predecessor:
      out.direct = {TransitionKind::predecessor, log_predecessor_, 0};
      return out;
    case map::Relation::left_neighbour:
      out.direct = {TransitionKind::left_neighbour, log_neighbour_, 0};
      return out;
    case map::Relation::right_neighbour:
      out.direct = {TransitionKind::right_neighbour, log_neighbour_, 0};
      return out;
    case map::Relation::none:
      break;
  }
  out.direct = {TransitionKind::unconnected, log_unconnected_, 0};
  if (!allow_two_hops_) return out;
  // Two links; of several, the heaviest, then the shortest skipped lane.
  const auto consider = [&](TransitionKind kind, double log_weight, double skipped_m) {
    if (!out.two_hops || log_weight > out.two_hops->log_weight ||
        (log_weight == out.two_hops->log_weight && skipped_m < out.two_hops->skipped_length_m))
      out.two_hops = TransitionOption{kind, log_weight, skipped_m};
  };
  const map::Lane& a = graph.lane(from);
  for (map::LaneIndex s : a.successors) {
    const map::Lane& middle = graph.lane(s);
    if (std::find(middle.successors.begin(), middle.successors.end(), to) != middle.successors.end())
      consider(TransitionKind::successor_of_successor, 2 * log_successor_, middle.length_m());
    // A neighbour of the successor: the vehicle crossed the lane joint and the lane line in the same step; the
    // successor itself is not skipped (the vehicle passes only its beginning).
    if (middle.left_neighbour == to)
      consider(TransitionKind::left_neighbour_of_successor, log_successor_ + log_neighbour_, 0);
    if (middle.right_neighbour == to)
      consider(TransitionKind::right_neighbour_of_successor, log_successor_ + log_neighbour_, 0);
  }
  const auto via_neighbour = [&](const std::optional<map::LaneIndex>& n, TransitionKind kind) {
    if (!n) return;
    const map::Lane& middle = graph.lane(*n);
    if (std::find(middle.successors.begin(), middle.successors.end(), to) != middle.successors.end())
      consider(kind, log_neighbour_ + log_successor_, 0);
  };
  via_neighbour(a.left_neighbour, TransitionKind::successor_of_left_neighbour);
  via_neighbour(a.right_neighbour, TransitionKind::successor_of_right_neighbour);
  return out;
}

LateralHeadingEmission::LateralHeadingEmission(const LaneAssignmentParams& params, LateralShape shape)
    : shape_(shape),
      inverse_sigma_(1.0 / params.lateral_sigma_m),
      inverse_variance_(1.0 / (params.lateral_sigma_m * params.lateral_sigma_m)),
      params_(params) {}

double direction_weight(double speed_mps, const LaneAssignmentParams& params) {
  if (speed_mps <= params.heading_min_speed_mps) return 0.0;
  return std::min(
      1.0, (speed_mps - params.heading_min_speed_mps) / (params.heading_full_speed_mps - params.heading_min_speed_mps));
}

std::vector<geometry::Point> lane_query_points(std::span<const KinematicState> states,
                                               const LaneAssignmentParams& params) {
  const std::size_t n = states.size();
  std::vector<geometry::Point> out(n);
  std::vector<double> along(n, 0.0);  // arc length of the smoothed path
  for (std::size_t k = 1; k < n; ++k) along[k] = along[k - 1] + (states[k].position - states[k - 1].position).norm();
  std::size_t j = 0;  // first sample at or beyond the target arc length (monotonic in k)
  for (std::size_t k = 0; k < n; ++k) {
    const KinematicState& s = states[k];
    out[k] = s.position;
    if (params.lookahead_m == 0.0) continue;
    const double target = along[k] + params.lookahead_m;
    j = std::max(j, k + 1);
    while (j < n && along[j] < target) ++j;
    if (j < n && states[j].t_s - s.t_s <= params.lookahead_max_time_s) {  // along[j - 1] < target <= along[j]
      const double t = (target - along[j - 1]) / (along[j] - along[j - 1]);
      out[k] = states[j - 1].position + t * (states[j].position - states[j - 1].position);
      continue;
    }
    // Slow, or no samples ahead: along the velocity, as far as its direction can be trusted. (The path ahead of a
    // slow car can be mostly sideways: SUMO cars change lanes at walking pace.)
    const double speed = s.speed_mps();
    const double weight = direction_weight(speed, params);
    if (weight > 0) out[k] = s.position + s.velocity * (weight * params.lookahead_m / speed);
  }
  return out;
}

double LateralHeadingEmission::log_probability(const geometry::Projection& on_lane, const KinematicState& state) const {
  const double log_p = shape_ == LateralShape::gaussian
                           ? -0.5 * on_lane.distance_m * on_lane.distance_m * inverse_variance_
                           : -on_lane.distance_m * inverse_sigma_;
  if (!params_.use_heading) return log_p;
  const double speed = state.speed_mps();
  const double weight = direction_weight(speed, params_);
  if (weight == 0.0) return log_p;
  const double cos_difference =
      (state.velocity.x() * std::cos(on_lane.heading_rad) + state.velocity.y() * std::sin(on_lane.heading_rad)) / speed;
  return log_p + weight * params_.heading_kappa * (cos_difference - 1.0);
}

namespace {

constexpr double kMinusInfinity = -std::numeric_limits<double>::infinity();

// Candidate lanes of every step, stored flat: step k owns [begin[k], begin[k+1]).
struct Candidates {
  std::vector<std::uint32_t> begin;
  std::vector<map::LaneIndex> lanes;
  std::vector<double> log_emission;
  std::vector<double> distance_m, lane_heading_rad;  // the query point's projection (0 on bridged steps)
  std::vector<bool> off_map;  // step had no lane within the radius (its set is bridged, with no evidence)
  std::size_t first_on_map = 0;

  std::size_t steps() const { return begin.size() - 1; }
  std::size_t count(std::size_t k) const { return begin[k + 1] - begin[k]; }
  std::span<const map::LaneIndex> of(std::size_t k) const { return {lanes.data() + begin[k], count(k)}; }
};

// The HMM of one track: the candidates with their emissions and, into every step k >= 1, the count(k - 1) x
// count(k) transition weights (log for Viterbi, linear for the scaled forward-backward pass).
struct Lattice {
  Candidates candidates;
  std::vector<std::uint32_t> weight_begin;  // step k's weights start here
  std::vector<double> log_weight, weight;
  std::vector<double> reach_m;  // distance covered since the last step with evidence, plus slack (two links)

  const double* log_weights_into(std::size_t k) const { return log_weight.data() + weight_begin[k]; }
  const double* weights_into(std::size_t k) const { return weight.data() + weight_begin[k]; }
};

// Transition options between two candidate sets, with the linear weights precomputed (the forward-backward pass
// works in the linear domain with per-step scaling).
struct Block {
  std::vector<map::LaneIndex> from, to;
  std::vector<TransitionOptions> options;
  std::vector<double> direct_weight, two_hop_weight;
};

bool same_lanes(std::span<const map::LaneIndex> a, const std::vector<map::LaneIndex>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
}

// The option a step takes between two lanes: direct if connected, else two links if the skipped lane fits in
// the step's reach, else unconnected.
const TransitionOption& choose(const TransitionOptions& o, double reach_m) {
  if (o.direct.kind != TransitionKind::unconnected) return o.direct;
  if (o.two_hops && o.two_hops->skipped_length_m <= reach_m) return *o.two_hops;
  return o.direct;
}

// How much each step's emission counts (LaneAssignmentParams::standing_speed_mps): 1, but 1 / N on each run of N
// consecutive steps slower than the standing speed, so a stand weighs as one observation.
std::vector<double> evidence_weights(std::span<const KinematicState> states, const LaneAssignmentParams& params) {
  const std::size_t n = states.size();
  std::vector<double> weight(n, 1.0);
  const auto standing = [&](std::size_t k) { return states[k].speed_mps() < params.standing_speed_mps; };
  for (std::size_t k = 0; k < n;) {
    if (!standing(k)) {
      ++k;
      continue;
    }
    std::size_t end = k;
    while (end < n && standing(end)) ++end;
    std::fill(weight.begin() + static_cast<std::ptrdiff_t>(k), weight.begin() + static_cast<std::ptrdiff_t>(end),
              1.0 / static_cast<double>(end - k));
    k = end;
  }
  return weight;
}

// Lanes near each step with their emissions; off-map runs checked and bridged. The spatial index is asked for the
// lanes within radius + margin of an anchor, and while the query point stays within the margin of it the
// candidates are the ones of that superset within the radius (the projection needed for the emission gives the
// distance): one index query every few steps.
std::variant<Candidates, NotLabelable> find_candidates(const map::LaneGraph& graph,
                                                       std::span<const KinematicState> states,
                                                       const LaneAssignmentParams& params,
                                                       const EmissionModel& emission) {
  const std::size_t n = states.size();
  std::vector<std::vector<map::LaneIndex>> near(n);
  std::vector<std::vector<double>> near_emission(n), near_distance(n), near_heading(n);
  Candidates c;
  c.off_map.assign(n, false);
  const std::vector<geometry::Point> query = lane_query_points(states, params);
  const std::vector<double> weight = evidence_weights(states, params);
  constexpr double superset_margin_m = 2.0;
  std::vector<map::LaneIndex> superset;
  std::optional<geometry::Point> anchor;
  for (std::size_t k = 0; k < n; ++k) {
    if (!anchor || (query[k] - *anchor).squaredNorm() > superset_margin_m * superset_margin_m) {
      graph.lanes_within(query[k], params.candidate_radius_m + superset_margin_m, superset);
      anchor = query[k];
    }
    for (map::LaneIndex lane : superset) {
      const geometry::Projection on_lane = graph.project(lane, query[k]);
      if (on_lane.distance_m > params.candidate_radius_m) continue;
      near[k].push_back(lane);
      near_emission[k].push_back(weight[k] * emission.log_probability(on_lane, states[k]));
      near_distance[k].push_back(on_lane.distance_m);
      near_heading[k].push_back(on_lane.heading_rad);
    }
    c.off_map[k] = near[k].empty();
  }
  std::optional<std::size_t> first_on_map;
  for (std::size_t k = 0; k < n;) {
    if (!c.off_map[k]) {
      if (!first_on_map) first_on_map = k;
      ++k;
      continue;
    }
    std::size_t end = k;
    while (end < n && c.off_map[end]) ++end;
    const std::size_t run = end - k;
    if (run == n)
      return NotLabelable{NotLabelableReason::off_map,
                          fmt::format("off the map: no lane within {:g} m of any sample", params.candidate_radius_m)};
    if (run > static_cast<std::size_t>(params.max_off_map_steps))
      return NotLabelable{NotLabelableReason::off_map,
                          fmt::format("off the map: no lane within {:g} m for {} steps from t={:.2f} s",
                                      params.candidate_radius_m, run, states[k].t_s)};
    k = end;
  }
  c.first_on_map = *first_on_map;
  for (std::size_t k = 0; k < n; ++k) {  // leading run: the set of the first on-map step; else the step before
    if (!c.off_map[k]) continue;
    near[k] = k < c.first_on_map ? near[c.first_on_map] : near[k - 1];
    near_emission[k].assign(near[k].size(), 0.0);  // no evidence
    near_distance[k].assign(near[k].size(), 0.0);
    near_heading[k].assign(near[k].size(), 0.0);
  }

  c.begin.reserve(n + 1);
  c.begin.push_back(0);
  for (std::size_t k = 0; k < n; ++k) {
    c.lanes.insert(c.lanes.end(), near[k].begin(), near[k].end());
    c.log_emission.insert(c.log_emission.end(), near_emission[k].begin(), near_emission[k].end());
    c.distance_m.insert(c.distance_m.end(), near_distance[k].begin(), near_distance[k].end());
    c.lane_heading_rad.insert(c.lane_heading_rad.end(), near_heading[k].begin(), near_heading[k].end());
    c.begin.push_back(static_cast<std::uint32_t>(c.lanes.size()));
  }
  return c;
}

// Effective transition weights into every step (log and linear), reusing the options while sets repeat.
// Transitions into a bridged step (and out of a leading bridged run) are stay-only: no evidence, no change.
Lattice connect(const map::LaneGraph& graph, std::span<const KinematicState> states, const LaneAssignmentParams& params,
                const TransitionModel& transitions, Candidates candidates) {
  const std::size_t n = states.size();
  Lattice lattice;
  const Candidates& c = lattice.candidates = std::move(candidates);
  std::vector<std::uint32_t>& weight_begin = lattice.weight_begin;
  weight_begin.assign(n + 1, 0);
  for (std::size_t k = 1; k < n; ++k)
    weight_begin[k + 1] = weight_begin[k] + static_cast<std::uint32_t>(c.count(k - 1) * c.count(k));
  lattice.log_weight.resize(weight_begin[n]);
  lattice.weight.resize(weight_begin[n]);
  lattice.reach_m.assign(n, 0.0);
  Block block;
  std::size_t last_on_map = c.first_on_map;
  for (std::size_t k = 1; k < n; ++k) {
    const auto from = c.of(k - 1);
    const auto to = c.of(k);
    double* lw = lattice.log_weight.data() + weight_begin[k];
    double* w = lattice.weight.data() + weight_begin[k];
    const bool identity = c.off_map[k] || (c.off_map[k - 1] && k - 1 < c.first_on_map);
    if (identity) {
      for (std::size_t i = 0; i < from.size(); ++i)
        for (std::size_t j = 0; j < to.size(); ++j) {
          const bool same = from[i] == to[j];
          lw[i * to.size() + j] = same ? 0.0 : kMinusInfinity;
          w[i * to.size() + j] = same ? 1.0 : 0.0;
        }
      continue;
    }
    const double dt = states[k].t_s - states[last_on_map].t_s;
    const double reach = 0.5 * (states[last_on_map].speed_mps() + states[k].speed_mps()) * dt + params.two_hop_slack_m;
    lattice.reach_m[k] = reach;
    last_on_map = k;
    if (!same_lanes(from, block.from) || !same_lanes(to, block.to)) {
      block.from.assign(from.begin(), from.end());
      block.to.assign(to.begin(), to.end());
      block.options.resize(from.size() * to.size());
      block.direct_weight.resize(block.options.size());
      block.two_hop_weight.resize(block.options.size());
      for (std::size_t i = 0; i < from.size(); ++i)
        for (std::size_t j = 0; j < to.size(); ++j) {
          const std::size_t e = i * to.size() + j;
          block.options[e] = transitions.options(graph, from[i], to[j]);
          block.direct_weight[e] = std::exp(block.options[e].direct.log_weight);
          block.two_hop_weight[e] = block.options[e].two_hops ? std::exp(block.options[e].two_hops->log_weight) : 0.0;
        }
    }
    for (std::size_t e = 0; e < block.options.size(); ++e) {
      const TransitionOptions& o = block.options[e];
      const bool use_two_hops =
          o.direct.kind == TransitionKind::unconnected && o.two_hops && o.two_hops->skipped_length_m <= reach;
      lw[e] = use_two_hops ? o.two_hops->log_weight : o.direct.log_weight;
      w[e] = use_two_hops ? block.two_hop_weight[e] : block.direct_weight[e];
    }
  }
  return lattice;
}

// The most likely path: the index of the chosen candidate of every step and its log-likelihood (-infinity when
// every path has a transition of weight 0).
struct BestPath {
  std::vector<std::uint32_t> chosen;
  double log_likelihood = kMinusInfinity;
};

// Viterbi in the log domain (paper sec. III-B).
BestPath viterbi(const Lattice& lattice) {
  const Candidates& c = lattice.candidates;
  const std::size_t n = c.steps();
  std::vector<std::uint32_t> back(c.lanes.size(), 0);
  std::vector<double> delta(c.log_emission.begin(), c.log_emission.begin() + c.count(0));
  std::vector<double> next;
  for (std::size_t k = 1; k < n; ++k) {
    const std::size_t m = c.count(k), p = c.count(k - 1);
    const double* lw = lattice.log_weights_into(k);
    next.assign(m, kMinusInfinity);
    for (std::size_t j = 0; j < m; ++j) {
      double best = kMinusInfinity;
      std::uint32_t arg = 0;
      for (std::size_t i = 0; i < p; ++i) {
        const double v = delta[i] + lw[i * m + j];
        if (v > best) {
          best = v;
          arg = static_cast<std::uint32_t>(i);
        }
      }
      next[j] = best + c.log_emission[c.begin[k] + j];
      back[c.begin[k] + j] = arg;
    }
    delta.swap(next);
  }
  BestPath best;
  std::vector<std::uint32_t>& chosen = best.chosen;
  chosen.assign(n, 0);
  chosen[n - 1] = static_cast<std::uint32_t>(std::max_element(delta.begin(), delta.end()) - delta.begin());
  best.log_likelihood = delta[chosen[n - 1]];
  for (std::size_t k = n - 1; k > 0; --k) chosen[k - 1] = back[c.begin[k] + chosen[k]];
  return best;
}

// Scaled forward-backward (Rabiner 1989): the posterior of every candidate, up to a per-step factor.
std::vector<double> posteriors(const Lattice& lattice) {
  const Candidates& c = lattice.candidates;
  const std::size_t n = c.steps();
  std::vector<double> likelihood(c.lanes.size());
  for (std::size_t k = 0; k < n; ++k) {
    const auto first = c.log_emission.begin() + c.begin[k];
    const double top = *std::max_element(first, first + static_cast<std::ptrdiff_t>(c.count(k)));
    for (std::size_t j = 0; j < c.count(k); ++j)
      likelihood[c.begin[k] + j] = std::exp(c.log_emission[c.begin[k] + j] - top);
  }
  const auto normalise = [](double* v, std::size_t size) {
    double sum = 0;
    for (std::size_t j = 0; j < size; ++j) sum += v[j];
    for (std::size_t j = 0; j < size; ++j) v[j] = sum > 0 ? v[j] / sum : 1.0 / static_cast<double>(size);
  };
  std::vector<double> forward(c.lanes.size()), backward(c.lanes.size());
  for (std::size_t j = 0; j < c.count(0); ++j) forward[j] = likelihood[j];
  normalise(forward.data(), c.count(0));
  for (std::size_t k = 1; k < n; ++k) {
    const std::size_t m = c.count(k), p = c.count(k - 1);
    const double* w = lattice.weights_into(k);
    double* f = forward.data() + c.begin[k];
    const double* prev = forward.data() + c.begin[k - 1];
    for (std::size_t j = 0; j < m; ++j) {
      double sum = 0;
      for (std::size_t i = 0; i < p; ++i) sum += prev[i] * w[i * m + j];
      f[j] = sum * likelihood[c.begin[k] + j];
    }
    normalise(f, m);
  }
  for (std::size_t j = 0; j < c.count(n - 1); ++j) backward[c.begin[n - 1] + j] = 1.0;
  for (std::size_t k = n - 1; k > 0; --k) {
    const std::size_t m = c.count(k), p = c.count(k - 1);
    const double* w = lattice.weights_into(k);
    const double* b = backward.data() + c.begin[k];
    double* out = backward.data() + c.begin[k - 1];
    for (std::size_t i = 0; i < p; ++i) {
      double sum = 0;
      for (std::size_t j = 0; j < m; ++j) sum += w[i * m + j] * likelihood[c.begin[k] + j] * b[j];
      out[i] = sum;
    }
    normalise(out, p);
  }
  for (std::size_t e = 0; e < forward.size(); ++e) forward[e] *= backward[e];
  return forward;
}

// The path of the chosen candidates, each step's confidence from the posteriors (see assign_lanes).
LanePath make_path(const map::LaneGraph& graph, const TransitionModel& transitions, const Lattice& lattice,
                   std::span<const std::uint32_t> chosen, std::span<const double> posterior) {
  const Candidates& c = lattice.candidates;
  const std::size_t n = c.steps();
  LanePath path;
  path.lanes.resize(n);
  path.transitions.assign(n, TransitionKind::stay);
  path.confidence.resize(n);
  path.candidates.resize(n);
  path.off_map = c.off_map;
  path.distance_m.resize(n);
  path.lane_heading_rad.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    path.lanes[k] = c.lanes[c.begin[k] + chosen[k]];
    path.distance_m[k] = c.distance_m[c.begin[k] + chosen[k]];
    path.lane_heading_rad[k] = c.lane_heading_rad[c.begin[k] + chosen[k]];
    path.candidates[k] = static_cast<unsigned>(c.count(k));
    double total = 0, same_place = 0;
    for (std::size_t j = 0; j < c.count(k); ++j) {
      const double p = posterior[c.begin[k] + j];
      total += p;
      const map::Relation r = graph.relation(path.lanes[k], c.lanes[c.begin[k] + j]);
      if (r == map::Relation::same || r == map::Relation::successor || r == map::Relation::predecessor) same_place += p;
    }
    path.confidence[k] = total > 0 ? std::clamp(same_place / total, 0.0, 1.0) : 0.0;
  }
  for (std::size_t k = 1; k < n; ++k) {
    if (path.lanes[k] == path.lanes[k - 1]) continue;  // stay (bridged steps always stay)
    path.transitions[k] = choose(transitions.options(graph, path.lanes[k - 1], path.lanes[k]), lattice.reach_m[k]).kind;
  }
  return path;
}

struct StepRun {
  std::size_t first = 0, last = 0;
};
// The first maximal run of steps [first, last] where `inside(k)` holds whose duration (t[last] - t[first]) passes
// `long_enough`, or nullopt: the run scan shared by the fallback's "outside its lanes too long" and wrong-way rules.
template <typename Inside, typename LongEnough>
std::optional<StepRun> first_run_lasting(std::span<const KinematicState> states, Inside inside,
                                         LongEnough long_enough) {
  const std::size_t n = states.size();
  for (std::size_t k = 0; k < n;) {
    if (!inside(k)) {
      ++k;
      continue;
    }
    std::size_t end = k;
    while (end < n && inside(end)) ++end;
    if (long_enough(states[end - 1].t_s - states[k].t_s)) return StepRun{k, end - 1};
    k = end;
  }
  return std::nullopt;
}

// Step k's smoothed velocity, fast enough to be trusted, points more than 90 degrees off its lane's heading.
bool against_its_lane(const LanePath& path, std::span<const KinematicState> states, const LaneAssignmentParams& params,
                      std::size_t k) {
  if (path.off_map[k]) return false;
  const KinematicState& s = states[k];
  if (s.speed_mps() < params.heading_full_speed_mps) return false;
  const double h = path.lane_heading_rad[k];
  return s.velocity.x() * std::cos(h) + s.velocity.y() * std::sin(h) < 0;
}

bool has_unconnected_transition(const LanePath& path) {
  return std::find(path.transitions.begin(), path.transitions.end(), TransitionKind::unconnected) !=
         path.transitions.end();
}

// A transition model without the paper's alpha: an unconnected direct option gets weight 0 (two links stay). Nor
// does it change lanes into or out of a junction lane: a vehicle cutting a corner across parallel turn lanes (SUMO's
// internal lanes of a fan-out, AV2's dual turns) would otherwise get an ll and an lr in the junction for the price
// of two neighbour weights, where the best path had only jumped.
class ConnectedOnly final : public TransitionModel {
 public:
  explicit ConnectedOnly(const TransitionModel& model) : model_(model) {}
  TransitionOptions options(const map::LaneGraph& graph, map::LaneIndex from, map::LaneIndex to) const override {
    TransitionOptions o = model_.options(graph, from, to);
    if (o.direct.kind == TransitionKind::unconnected) o.direct.log_weight = kMinusInfinity;
    const bool junction = graph.lane(from).in_intersection || graph.lane(to).in_intersection;
    if (junction && lane_change_side(o.direct.kind) != 0) o.direct.log_weight = kMinusInfinity;
    if (junction && o.two_hops && lane_change_side(o.two_hops->kind) != 0) o.two_hops->log_weight = kMinusInfinity;
    return o;
  }

 private:
  const TransitionModel& model_;
};

// Why a connected path does not explain the track (see assign_lanes), or nullopt when it stays within the bounds.
std::optional<std::string> connected_path_problem(const map::LaneGraph& graph, std::span<const KinematicState> states,
                                                  const LaneAssignmentParams& params, const LanePath& path) {
  const std::size_t n = path.lanes.size();
  const auto outside_m = [&](std::size_t k) {
    return path.off_map[k] ? 0.0 : path.distance_m[k] - 0.5 * graph.lane(path.lanes[k]).width_m;
  };
  std::size_t farthest = 0;
  for (std::size_t k = 1; k < n; ++k)
    if (outside_m(k) > outside_m(farthest)) farthest = k;
  if (outside_m(farthest) > params.connected_max_outside_m)
    return fmt::format("strays {:.1f} m outside lane {} at t={:.2f} s (lanes.connected_max_outside_m = {:g})",
                       outside_m(farthest), graph.lane(path.lanes[farthest]).external_id, states[farthest].t_s,
                       params.connected_max_outside_m);
  if (const auto run = first_run_lasting(
          states, [&](std::size_t k) { return outside_m(k) > 0; },
          [&](double duration_s) { return duration_s > params.connected_max_outside_s; }))
    return fmt::format(
        "stays outside its lanes for {:.1f} s from t={:.2f} s (lane {}; "
        "lanes.connected_max_outside_s = {:g})",
        states[run->last].t_s - states[run->first].t_s, states[run->first].t_s,
        graph.lane(path.lanes[run->first]).external_id, params.connected_max_outside_s);
  // However briefly (and whatever lanes.wrong_way_min_s): a turned-round vehicle explained by the lane it came on.
  for (std::size_t k = 0; k < n; ++k)
    if (against_its_lane(path, states, params, k))
      return fmt::format("drives against lane {} at t={:.2f} s", graph.lane(path.lanes[k]).external_id, states[k].t_s);
  return std::nullopt;
}

// The best fully connected path over the lattice, taken instead of `best` (whose path has an unconnected
// transition) when it explains the track within the bounds.
LanePath connected_fallback(const map::LaneGraph& graph, std::span<const KinematicState> states,
                            const LaneAssignmentParams& params, const TransitionModel& transitions,
                            const Lattice& lattice, double best_log_likelihood, LanePath best) {
  const ConnectedOnly connected_only(transitions);
  const Lattice connected = connect(graph, states, params, connected_only, lattice.candidates);
  const BestPath found = viterbi(connected);
  ConnectedFallback fallback;
  fallback.log_likelihood_gap_nats = best_log_likelihood - found.log_likelihood;
  if (found.log_likelihood == kMinusInfinity) {
    fallback.detail = fmt::format("no connected lane sequence through the lanes within {:g} m explains the track",
                                  params.candidate_radius_m);
    best.connected_fallback = std::move(fallback);
    return best;
  }
  LanePath path = make_path(graph, connected_only, connected, found.chosen, posteriors(connected));
  if (auto problem = connected_path_problem(graph, states, params, path)) {
    fallback.detail =
        fmt::format("the best connected path ({:.1f} nats less likely) {}", fallback.log_likelihood_gap_nats, *problem);
    best.connected_fallback = std::move(fallback);
    return best;
  }
  fallback.accepted = true;
  fallback.detail = fmt::format("the best connected path, {:.1f} nats less likely, stays within the bounds",
                                fallback.log_likelihood_gap_nats);
  path.connected_fallback = std::move(fallback);
  return path;
}

}  // namespace

std::optional<AgainstLane> first_stretch_against_lanes(const LanePath& path, std::span<const KinematicState> states,
                                                       const LaneAssignmentParams& params) {
  if (params.wrong_way_min_s <= 0) return std::nullopt;
  const auto run = first_run_lasting(
      states, [&](std::size_t k) { return against_its_lane(path, states, params, k); },
      [&](double duration_s) { return duration_s >= params.wrong_way_min_s; });
  if (!run) return std::nullopt;
  return AgainstLane{run->first, run->last};
}

std::variant<LanePath, NotLabelable> assign_lanes(const map::LaneGraph& graph, std::span<const KinematicState> states,
                                                  const LaneAssignmentParams& params) {
  const LaneModels models = make_lane_models(params);
  return assign_lanes(graph, states, params, *models.emission, *models.transitions);
}

std::variant<LanePath, NotLabelable> assign_lanes(const map::LaneGraph& graph, std::span<const KinematicState> states,
                                                  const LaneAssignmentParams& params, const EmissionModel& emission,
                                                  const TransitionModel& transitions) {
  if (states.empty()) return NotLabelable{NotLabelableReason::too_few_samples, "too few samples (none)"};
  auto candidates = find_candidates(graph, states, params, emission);
  if (auto* failure = std::get_if<NotLabelable>(&candidates)) return std::move(*failure);
  const Lattice lattice = connect(graph, states, params, transitions, std::move(std::get<Candidates>(candidates)));
  const BestPath best = viterbi(lattice);
  LanePath path = make_path(graph, transitions, lattice, best.chosen, posteriors(lattice));
  // Only tracks whose best path needs alpha pay for the fallback: a normal track costs what it did before.
  if (!params.connected_fallback || !has_unconnected_transition(path)) return path;
  return connected_fallback(graph, states, params, transitions, lattice, best.log_likelihood, std::move(path));
}

}  // namespace actseq::labeler
