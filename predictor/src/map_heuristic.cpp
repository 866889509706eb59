#include "actseq/predictor/map_heuristic.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/map/geometry.hpp"
#include "actseq/predictor/raster.hpp"

namespace actseq::predictor {

namespace {

using data::Action;
using data::action_count;
using map::LaneIndex;

// Per step, the probability of each class (the mixture before the floor).
using StepTable = std::vector<std::array<double, action_count>>;

std::size_t index_of(Action a) { return static_cast<std::size_t>(a); }

Action label_of(map::TurnDirection turn) {
  switch (turn) {
    case map::TurnDirection::left:
      return Action::turn_left;
    case map::TurnDirection::right:
      return Action::turn_right;
    default:
      return Action::cruise;
  }
}

struct LanePosition {
  LaneIndex lane;
  geometry::Projection projection;
};

std::optional<LanePosition> current_lane(const map::LaneGraph& lanes, const geometry::Point& position, double heading,
                                         const MapHeuristicParams& params) {
  thread_local std::vector<LaneIndex> candidates;
  lanes.lanes_within(position, params.lane_search_radius_m, candidates);
  std::optional<LanePosition> best;
  double best_cost = 0;
  for (const LaneIndex id : candidates) {
    const geometry::Projection p = lanes.project(id, position);
    const double heading_difference = std::abs(geometry::wrap_angle(p.heading_rad - heading));
    if (heading_difference > params.max_heading_difference_rad || p.distance_m > params.lane_search_radius_m) continue;
    const double cost = p.distance_m + params.heading_weight_m_per_rad * heading_difference;
    if (!best || cost < best_cost || (cost == best_cost && id.value() < best->lane.value())) {
      best = LanePosition{id, p};
      best_cost = cost;
    }
  }
  return best;
}

// Adds `weight` to the label of the lane the target is on at each step from `first_step` on, following successors
// from `lane`, where the target reaches this lane's start after `lane_start_m` of travel (negative: already on it).
void follow(const map::LaneGraph& lanes, LaneIndex lane, double lane_start_m, std::span<const double> travel_m,
            std::size_t first_step, double weight, std::size_t depth, std::size_t max_depth, StepTable& out) {
  const map::Lane& l = lanes.lane(lane);
  const double lane_end_m = lane_start_m + l.length_m();
  std::size_t step = first_step;
  const std::size_t label = index_of(label_of(l.turn));
  const bool last = l.successors.empty() || depth + 1 >= max_depth;
  for (; step < travel_m.size() && (last || travel_m[step] < lane_end_m); ++step) out[step][label] += weight;
  if (step == travel_m.size()) return;
  const double share = weight / static_cast<double>(l.successors.size());
  for (const LaneIndex next : l.successors)
    follow(lanes, next, lane_end_m, travel_m, step, share, depth + 1, max_depth, out);
}

// Mean of the last `steps` observed velocities (at least one; absent steps skipped).
Eigen::Vector2d recent_velocity(const data::AgentHistory& target, std::size_t steps) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  std::size_t n = 0;
  for (std::size_t k = target.observed.size(); k-- > 0 && n < steps;) {
    if (!target.observed[k]) continue;
    sum += Eigen::Vector2d(target.observed[k]->vx_mps, target.observed[k]->vy_mps);
    ++n;
  }
  return n == 0 ? sum : Eigen::Vector2d(sum / static_cast<double>(n));
}

}  // namespace

void MapHeuristicParams::validate() const {
  const auto positive = [](double v, const char* name) {
    if (!std::isfinite(v) || v <= 0) throw ConfigError(fmt::format("map heuristic: {} must be > 0 (got {})", name, v));
  };
  positive(lane_search_radius_m, "lane_search_radius_m");
  positive(max_heading_difference_rad, "max_heading_difference_rad");
  positive(certain_lateral_speed_mps, "certain_lateral_speed_mps");
  positive(max_lane_change_s, "max_lane_change_s");
  if (!std::isfinite(heading_weight_m_per_rad) || heading_weight_m_per_rad < 0)
    throw ConfigError("map heuristic: heading_weight_m_per_rad must be >= 0");
  if (!std::isfinite(min_lateral_speed_mps) || min_lateral_speed_mps < 0 ||
      min_lateral_speed_mps >= certain_lateral_speed_mps)
    throw ConfigError("map heuristic: need 0 <= min_lateral_speed_mps < certain_lateral_speed_mps");
  if (lateral_velocity_steps == 0 || acceleration_window_steps == 0 || max_lane_depth == 0)
    throw ConfigError("map heuristic: step windows and max_lane_depth must be >= 1");
  if (!std::isfinite(class_floor) || class_floor < 0 || class_floor >= 0.2)
    throw ConfigError(fmt::format("map heuristic: class_floor must be in [0, 0.2) (got {})", class_floor));
}

void map_heuristic_predict(const data::Sample& sample, const map::LaneGraph& lanes, const MapHeuristicParams& params,
                           double step_s, std::span<float> out) {
  if (out.empty() || out.size() % action_count != 0)
    throw ConfigError(fmt::format("map heuristic: output of {} values is not steps x 5", out.size()));
  const std::size_t steps = out.size() / action_count;
  const data::AgentHistory& target = sample.target_agent();
  const geometry::Point position(sample.origin_x_m, sample.origin_y_m);
  const double heading = target_heading_rad(sample, &lanes);
  StepTable table(steps, std::array<double, action_count>{});

  const std::optional<LanePosition> on = current_lane(lanes, position, heading, params);
  if (!on) {
    for (auto& row : table) row[index_of(Action::cruise)] = 1.0;
  } else {
    // Along-track travel per future step: speed and acceleration along the heading, never reversing.
    const Eigen::Vector2d direction(std::cos(heading), std::sin(heading));
    const Eigen::Vector2d now = recent_velocity(target, 1);
    const double speed = std::max(0.0, now.dot(direction));
    double acceleration = 0;
    const std::size_t window = std::min(params.acceleration_window_steps, target.observed.size() - 1);
    const auto& earlier = target.observed[target.observed.size() - 1 - window];
    if (window > 0 && earlier)
      acceleration = (speed - std::max(0.0, Eigen::Vector2d(earlier->vx_mps, earlier->vy_mps).dot(direction))) /
                     (static_cast<double>(window) * step_s);
    std::vector<double> travel_m(steps);
    for (std::size_t k = 0; k < steps; ++k) {
      const double t = static_cast<double>(k + 1) * step_s;
      const double stop_s = acceleration < 0 ? speed / -acceleration : t;
      const double tt = std::min(t, stop_s);
      travel_m[k] = speed * tt + 0.5 * acceleration * tt * tt;
    }

    // Lateral state against the current lane (positive left).
    const map::Lane& lane = lanes.lane(on->lane);
    const Eigen::Vector2d left_normal(-std::sin(on->projection.heading_rad), std::cos(on->projection.heading_rad));
    const double d = on->projection.d_m;
    const double v_lat = recent_velocity(target, params.lateral_velocity_steps).dot(left_normal);
    const double p_change = std::clamp((std::abs(v_lat) - params.min_lateral_speed_mps) /
                                           (params.certain_lateral_speed_mps - params.min_lateral_speed_mps),
                                       0.0, 1.0);
    const bool to_left = v_lat > 0;
    const bool leaving_centre = d * v_lat >= 0;
    // Starting: the change goes to the neighbour on that side. Finishing: it came from the other side, ends here.
    const std::optional<LaneIndex> side = to_left ? lane.left_neighbour : lane.right_neighbour;
    const std::optional<LaneIndex> came_from = to_left ? lane.right_neighbour : lane.left_neighbour;
    std::optional<LaneIndex> ends_on;
    double change_s = 0;
    if (p_change > 0 && leaving_centre && side) {
      ends_on = side;
      change_s = (lane.width_m - std::abs(d)) / std::abs(v_lat);
    } else if (p_change > 0 && !leaving_centre && came_from) {
      ends_on = on->lane;
      change_s = std::abs(d) / std::abs(v_lat);
    }
    const double p = ends_on ? p_change : 0.0;
    const auto follow_from = [&](LaneIndex start, double s_m, std::size_t first_step, double weight) {
      follow(lanes, start, -s_m, travel_m, first_step, weight, 0, params.max_lane_depth, table);
    };
    if (p < 1) follow_from(on->lane, on->projection.s_m, 0, 1 - p);
    if (p > 0) {
      const std::size_t change_steps = std::min(
          steps, static_cast<std::size_t>(std::ceil(std::min(change_s, params.max_lane_change_s) / step_s - 1e-9)));
      const std::size_t change = index_of(to_left ? Action::change_left : Action::change_right);
      for (std::size_t k = 0; k < change_steps; ++k) table[k][change] += p;
      if (change_steps < steps) follow_from(*ends_on, lanes.project(*ends_on, position).s_m, change_steps, p);
    }
  }
  const double floor = params.class_floor;
  for (std::size_t k = 0; k < steps; ++k)
    for (std::size_t c = 0; c < action_count; ++c)
      out[k * action_count + c] = static_cast<float>((1 - action_count * floor) * table[k][c] + floor);
}

MapHeuristicBaseline::MapHeuristicBaseline(const data::DatasetReader& dataset, MapHeuristicParams params)
    : params_(params),
      steps_(dataset.manifest().build.window.future_steps),
      step_s_(dataset.manifest().build.window.step_s),
      maps_(std::make_unique<MapCache>(dataset)) {
  params_.validate();
}

MapHeuristicBaseline::~MapHeuristicBaseline() = default;

void MapHeuristicBaseline::predict(const data::Sample& sample, std::span<float> out) const {
  if (out.size() != steps_ * action_count)
    throw ConfigError(fmt::format("map heuristic: output of {} values, not {}", out.size(), steps_ * action_count));
  map_heuristic_predict(sample, *maps_->get(sample.map_key), params_, step_s_, out);
}

}  // namespace actseq::predictor
