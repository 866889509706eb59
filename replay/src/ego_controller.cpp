// The gap-opening controller, the oracle's lane-change timeline and the views read from the simulator.
#include "actseq/replay/ego_controller.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <tuple>
#include <utility>

#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"
#include "actseq/sim/ground_truth.hpp"

namespace actseq::replay {

std::string_view to_string(EgoPolicy policy) {
  switch (policy) {
    case EgoPolicy::default_driver:
      return "default";
    case EgoPolicy::prediction:
      return "prediction";
    case EgoPolicy::oracle:
      return "oracle";
  }
  return "default";
}

std::optional<EgoPolicy> parse_ego_policy(std::string_view text) {
  for (const EgoPolicy policy : all_ego_policies)
    if (to_string(policy) == text) return policy;
  return std::nullopt;
}

std::string_view to_string(GapDecision decision) { return decision == GapDecision::yield ? "yield" : "open"; }

std::optional<GapDecision> parse_gap_decision(std::string_view text) {
  if (text == "open") return GapDecision::open;
  if (text == "yield") return GapDecision::yield;
  return std::nullopt;
}

namespace {

void check_range(const char* name, double value, double min, double max, bool min_open = false) {
  const bool above_min = min_open ? value > min : value >= min;
  if (!std::isfinite(value) || !above_min || value > max)
    throw ConfigError(
        fmt::format("gap opening: {} = {} is out of range {}{}, {}]", name, value, min_open ? "(" : "[", min, max));
}

}  // namespace

void GapOpeningParams::validate() const {
  check_range("cut_in_threshold", cut_in_threshold, 0.05, 1.0);
  check_range("horizon_s", horizon_s, 0.0, 3.0, true);
  check_range("target_time_gap_s", target_time_gap_s, 0.5, 4.0);
  check_range("max_decel_mps2", max_decel_mps2, 0.3, 3.0);
  check_range("max_gap_ahead_m", max_gap_ahead_m, 5.0, 150.0);
  check_range("max_behind_m", max_behind_m, 0.0, 30.0);
}

std::optional<AdjacentAhead> adjacent_ahead(const EgoView& ego, const NeighbourView& neighbour,
                                            const GapOpeningParams& params) {
  const geometry::Point forward(std::cos(ego.heading_rad), std::sin(ego.heading_rad));
  const geometry::Point relative = neighbour.front_m - ego.front_m;
  Side side = Side::left;
  const bool same_edge = !ego.road_id.empty() && ego.road_id.front() != ':' && neighbour.road_id == ego.road_id;
  if (same_edge) {
    const int offset = neighbour.lane_index - ego.lane_index;
    if (offset != 1 && offset != -1) return std::nullopt;
    side = offset > 0 ? Side::left : Side::right;
  } else if (params.geometric_adjacency) {
    // One lane to the side by position (lanes are about 3.2 m wide), driving the same way.
    constexpr double min_lateral_m = 1.6;
    constexpr double max_lateral_m = 4.8;
    constexpr double max_heading_difference_rad = 30.0 * std::numbers::pi / 180.0;
    const double lateral_m = forward.x() * relative.y() - forward.y() * relative.x();  // > 0: on the left
    if (std::abs(lateral_m) < min_lateral_m || std::abs(lateral_m) > max_lateral_m) return std::nullopt;
    if (std::abs(geometry::wrap_angle(neighbour.heading_rad - ego.heading_rad)) > max_heading_difference_rad)
      return std::nullopt;
    side = lateral_m > 0 ? Side::left : Side::right;
  } else {
    return std::nullopt;
  }
  const double front_ahead_m = relative.dot(forward);
  if (front_ahead_m <= -params.max_behind_m) return std::nullopt;
  const double gap_m = front_ahead_m - neighbour.length_m;
  if (gap_m > params.max_gap_ahead_m) return std::nullopt;
  return AdjacentAhead{side, gap_m};
}

double cut_in_probability(const LaneChangeOutlook& outlook, Side neighbour_side) {
  return neighbour_side == Side::left ? outlook.change_right : outlook.change_left;
}

namespace {

// decide_gap_opening's v* for one neighbour, clamped to [max(0, v_e - max_decel h), v_e].
double gap_opening_speed(double ego_speed_mps, double gap_m, double neighbour_speed_mps,
                         const GapOpeningParams& params) {
  const double h = params.horizon_s;
  const double v_e = std::max(0.0, ego_speed_mps);
  const double slowest_allowed = std::max(0.0, v_e - params.max_decel_mps2 * h);
  const double wanted =
      (std::max(0.0, gap_m) + h * (neighbour_speed_mps - v_e / 2)) / (params.target_time_gap_s + h / 2);
  return std::clamp(wanted, slowest_allowed, v_e);
}

constexpr double kOpensByItself_mps = 1e-6;  // v* this close to v_e: the gap opens without the ego's help

}  // namespace

namespace {

// Which cars the ego opens a gap for: any predicted cut-in (open), or only one already inside the wanted gap (yield).
enum class CutInsConsidered : std::uint8_t { any, inside_wanted_gap };

// The strongest gap opening any neighbour asks for (the lowest v* over the neighbours whose cut-in probability
// reaches the threshold), with its duration; no target speed when none asks for one.
GapOpeningDecision strongest_gap_opening(const EgoView& ego, std::span<const NeighbourOutlook> neighbours,
                                         const GapOpeningParams& params, CutInsConsidered considered) {
  GapOpeningDecision decision;
  const double v_e = std::max(0.0, ego.speed_mps);
  for (const NeighbourOutlook& n : neighbours) {
    const std::optional<AdjacentAhead> where = adjacent_ahead(ego, n.neighbour, params);
    if (!where) continue;
    const double p = cut_in_probability(n.outlook, where->side);
    if (p < params.cut_in_threshold) continue;
    // yield: opening for a car further ahead than the wanted gap invites the next driver into it.
    if (considered == CutInsConsidered::inside_wanted_gap && where->gap_m >= params.target_time_gap_s * v_e) continue;
    const double target = gap_opening_speed(v_e, where->gap_m, n.neighbour.speed_mps, params);
    if (target >= v_e - kOpensByItself_mps) continue;
    if (decision.target_speed_mps && *decision.target_speed_mps <= target) continue;
    decision.target_speed_mps = target;
    decision.cause_id = n.neighbour.id;
    decision.cut_in_probability = p;
  }
  if (decision.target_speed_mps) decision.duration_s = (v_e - *decision.target_speed_mps) / params.max_decel_mps2;
  return decision;
}

}  // namespace

GapOpeningDecision decide_gap_opening(const EgoView& ego, std::span<const NeighbourOutlook> neighbours,
                                      const GapOpeningParams& params) {
  return strongest_gap_opening(ego, neighbours, params, CutInsConsidered::any);
}

bool in_lane_ahead(const EgoView& ego, const NeighbourView& neighbour, const GapOpeningParams& params) {
  const geometry::Point forward(std::cos(ego.heading_rad), std::sin(ego.heading_rad));
  const geometry::Point relative = neighbour.front_m - ego.front_m;
  if (relative.dot(forward) <= 0) return false;
  if (!ego.road_id.empty() && neighbour.road_id == ego.road_id && neighbour.lane_index == ego.lane_index) return true;
  if (!params.geometric_adjacency) return false;
  constexpr double max_lateral_m = 1.6;  // half a lane
  constexpr double max_heading_difference_rad = 30.0 * std::numbers::pi / 180.0;
  const double lateral_m = forward.x() * relative.y() - forward.y() * relative.x();
  return std::abs(lateral_m) < max_lateral_m &&
         std::abs(geometry::wrap_angle(neighbour.heading_rad - ego.heading_rad)) <= max_heading_difference_rad;
}

CutInYield::CutInYield(const GapOpeningParams& params) : params_(params) { params_.validate(); }

GapOpeningDecision CutInYield::decide(const EgoView& ego, std::span<const NeighbourOutlook> neighbours, double now_s) {
  constexpr double extra_hold_s = 2.0;  // the cut-in is seen when the lane id flips, after the move began
  const double v_e = std::max(0.0, ego.speed_mps);
  GapOpeningDecision decision;
  if (commitment_) {
    const auto cause = std::find_if(neighbours.begin(), neighbours.end(),
                                    [&](const NeighbourOutlook& n) { return n.neighbour.id == commitment_->cause_id; });
    const std::optional<AdjacentAhead> where =
        cause == neighbours.end() ? std::nullopt : adjacent_ahead(ego, cause->neighbour, params_);
    const bool over = cause == neighbours.end() || !where || in_lane_ahead(ego, cause->neighbour, params_) ||
                      now_s - commitment_->since_s > params_.horizon_s + extra_hold_s;
    if (over) {
      commitment_.reset();
      return decision;
    }
    // Held at the current speed when the gap has opened enough: speeding up would close it again.
    decision.target_speed_mps = gap_opening_speed(v_e, where->gap_m, cause->neighbour.speed_mps, params_);
    decision.cause_id = commitment_->cause_id;
    decision.cut_in_probability = commitment_->cut_in_probability;
    decision.duration_s = (v_e - *decision.target_speed_mps) / params_.max_decel_mps2;
    return decision;
  }
  decision = strongest_gap_opening(ego, neighbours, params_, CutInsConsidered::inside_wanted_gap);
  if (decision.target_speed_mps) commitment_ = Commitment{decision.cause_id, now_s, decision.cut_in_probability};
  return decision;
}

LaneChangeOutlook outlook_from_prediction(std::span<const std::array<float, data::action_count>> steps,
                                          double made_at_s, double now_s, double horizon_s, double step_s) {
  LaneChangeOutlook outlook;
  constexpr auto left = static_cast<std::size_t>(data::Action::change_left);
  constexpr auto right = static_cast<std::size_t>(data::Action::change_right);
  constexpr double slack_s = 1e-6;  // step times are sums of 0.1 s: compare with a little room
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const double t_s = made_at_s + static_cast<double>(k + 1) * step_s;
    if (t_s < now_s - slack_s || t_s > now_s + horizon_s + slack_s) continue;
    outlook.change_left = std::max(outlook.change_left, static_cast<double>(steps[k][left]));
    outlook.change_right = std::max(outlook.change_right, static_cast<double>(steps[k][right]));
  }
  return outlook;
}

LaneChangeTimeline::LaneChangeTimeline(std::vector<LaneChangeEvent> events) : events_(std::move(events)) {
  std::sort(events_.begin(), events_.end(), [](const LaneChangeEvent& a, const LaneChangeEvent& b) {
    return std::tie(a.vehicle_id, a.start_s) < std::tie(b.vehicle_id, b.start_s);
  });
}

namespace {

// The events of one vehicle: a contiguous range of the sorted list.
std::span<const LaneChangeEvent> events_of(const std::vector<LaneChangeEvent>& events, const std::string& id) {
  const auto first = std::lower_bound(events.begin(), events.end(), id,
                                      [](const LaneChangeEvent& e, const std::string& v) { return e.vehicle_id < v; });
  auto last = first;
  while (last != events.end() && last->vehicle_id == id) ++last;
  return {first, last};
}

}  // namespace

LaneChangeOutlook LaneChangeTimeline::outlook(const std::string& vehicle_id, double now_s, double horizon_s) const {
  LaneChangeOutlook outlook;
  for (const LaneChangeEvent& e : events_of(events_, vehicle_id)) {
    if (e.end_s < now_s || e.start_s > now_s + horizon_s) continue;
    (e.direction == Side::left ? outlook.change_left : outlook.change_right) = 1.0;
  }
  return outlook;
}

bool LaneChangeTimeline::changes_lanes(const std::string& vehicle_id, double from_s, double to_s) const {
  const auto events = events_of(events_, vehicle_id);
  return std::any_of(events.begin(), events.end(),
                     [&](const LaneChangeEvent& e) { return e.end_s >= from_s && e.start_s <= to_s; });
}

namespace {
// A vehicle missing from more steps than this (a teleport, a hook not called) ends its maneuver.
constexpr double kMaxPauseInManeuver_s = 0.35;
}  // namespace

void LaneChangeRecorder::observe(double time_s, const std::string& vehicle_id, double lateral_speed_mps) {
  const auto open = std::find_if(open_.begin(), open_.end(), [&](const auto& o) { return o.first == vehicle_id; });
  const bool moving = std::abs(lateral_speed_mps) > sim::lane_change_speed_threshold_mps;
  const Side direction = lateral_speed_mps > 0 ? Side::left : Side::right;
  if (open != open_.end()) {
    // A maneuver ends at its last moving step, or when the vehicle turns the other way (a change straight back).
    if (moving && direction == open->second.direction && time_s - open->second.last_s < kMaxPauseInManeuver_s) {
      open->second.last_s = time_s;
      return;
    }
    done_.push_back({vehicle_id, open->second.start_s, open->second.last_s, open->second.direction});
    open_.erase(open);
  }
  if (moving) open_.emplace_back(vehicle_id, Open{time_s, time_s, direction});
}

LaneChangeTimeline LaneChangeRecorder::finish() && {
  for (const auto& [id, o] : open_) done_.push_back({id, o.start_s, o.last_s, o.direction});
  open_.clear();
  return LaneChangeTimeline(std::move(done_));
}

std::string format_lane_changes_csv(const LaneChangeTimeline& timeline) {
  std::string out = "VEHICLE_ID,START_S,END_S,DIRECTION\n";
  for (const LaneChangeEvent& e : timeline.events())
    out += fmt::format("{},{:.3f},{:.3f},{}\n", e.vehicle_id, e.start_s, e.end_s,
                       e.direction == Side::left ? "left" : "right");
  return out;
}

LaneChangeTimeline parse_lane_changes_csv(std::string_view text, const std::string& source) {
  std::vector<LaneChangeEvent> events;
  long line_number = 0;
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    const std::string_view line = trim(text.substr(begin, end - begin));
    begin = end + 1;
    ++line_number;
    if (line_number == 1) {
      if (line != "VEHICLE_ID,START_S,END_S,DIRECTION")
        throw InputError(source, line_number, "expected the header VEHICLE_ID,START_S,END_S,DIRECTION");
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string_view> fields;
    std::size_t from = 0;
    for (std::size_t comma = line.find(','); comma != std::string_view::npos; comma = line.find(',', from)) {
      fields.push_back(line.substr(from, comma - from));
      from = comma + 1;
    }
    fields.push_back(line.substr(from));
    if (fields.size() != 4 || fields[0].empty())
      throw InputError(source, line_number, "expected 4 fields VEHICLE_ID,START_S,END_S,DIRECTION");
    LaneChangeEvent e;
    e.vehicle_id = std::string(fields[0]);
    const auto number = [&](std::string_view field, const char* name) {
      const std::optional<double> value = parse_finite_double(field);
      if (!value) throw InputError(source, line_number, fmt::format("{} '{}' is not a finite number", name, field));
      return *value;
    };
    e.start_s = number(fields[1], "START_S");
    e.end_s = number(fields[2], "END_S");
    if (e.end_s < e.start_s) throw InputError(source, line_number, "END_S is before START_S");
    if (fields[3] == "left") {
      e.direction = Side::left;
    } else if (fields[3] == "right") {
      e.direction = Side::right;
    } else {
      throw InputError(source, line_number, fmt::format("DIRECTION must be left or right, not '{}'", fields[3]));
    }
    events.push_back(std::move(e));
  }
  if (line_number == 0)
    throw InputError(source, 1, "empty file: expected the header VEHICLE_ID,START_S,END_S,DIRECTION");
  return LaneChangeTimeline(std::move(events));
}

EgoView observe_ego(const sim::Simulator& simulator, const std::string& ego_id) {
  const sim::VehicleState state = simulator.vehicle_state(ego_id);
  const sim::VehicleRoad road = simulator.vehicle_road(ego_id);
  return EgoView{road.road_id, road.lane_index, state.front_m, sim::heading_from_sumo_angle(state.angle_deg),
                 state.speed_mps};
}

EgoController::EgoController(const GapOpeningParams& params) : params_(params) { params_.validate(); }

void EgoController::apply(sim::Simulator& simulator, const std::string& ego_id, const GapOpeningDecision& decision) {
  if (decision.target_speed_mps) {
    // Asked again every step: the ramp follows the gap as it changes (SUMO's safe speed still bounds the ego).
    simulator.change_speed(ego_id, *decision.target_speed_mps, std::max(decision.duration_s, 0.1));
    if (!intervening_) ++interventions_;
    intervening_ = true;
    ++steps_intervening_;
    return;
  }
  if (intervening_) simulator.release_speed(ego_id);
  intervening_ = false;
}

}  // namespace actseq::replay
