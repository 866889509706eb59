#include "labeler_fixtures.hpp"

#include <cmath>
#include <numbers>

#include "actseq/core/error.hpp"
#include "actseq/map/geometry.hpp"

namespace actseq::test {

using geometry::Point;

namespace {

std::vector<Point> straight(Point a, Point b, int points = 11) {
  std::vector<Point> line;
  for (int i = 0; i < points; ++i) line.push_back(a + (b - a) * (static_cast<double>(i) / (points - 1)));
  return line;
}

map::LaneSpec spec(std::string id, std::vector<Point> line, std::vector<std::string> successors = {}) {
  map::LaneSpec s;
  s.external_id = std::move(id);
  s.centerline = std::move(line);
  s.successors = std::move(successors);
  s.width_m = 3.5;
  return s;
}

}  // namespace

map::LaneGraph curved_road() {
  map::LaneGraphBuilder builder;
  builder.add(spec("c0", straight({-100, 0}, {0, 0}), {"bend"}));
  std::vector<Point> arc;
  constexpr double radius = 60;
  for (int i = 0; i <= 30; ++i) {
    const double a = -std::numbers::pi / 2 + (std::numbers::pi / 2) * i / 30.0;
    arc.emplace_back(radius * std::cos(a), radius + radius * std::sin(a));
  }
  builder.add(spec("bend", arc, {"c2"}));
  builder.add(spec("c2", straight({60, 60}, {60, 160}), {}));
  return std::move(builder).build();
}

map::LaneGraph two_lane_turn_approach() {
  map::LaneGraphBuilder builder;
  auto l0 = spec("L0", straight({0, 3.5}, {50, 3.5}), {"L1"});
  l0.right_neighbour = "R0";
  auto l1 = spec("L1", straight({50, 3.5}, {100, 3.5}), {"LT"});
  l1.right_neighbour = "R1";
  auto r0 = spec("R0", straight({0, 0}, {50, 0}), {"R1"});
  r0.left_neighbour = "L0";
  auto r1 = spec("R1", straight({50, 0}, {100, 0}), {"R2"});
  r1.left_neighbour = "L1";
  std::vector<Point> turn;  // quarter circle from (100, 3.5) heading east to (106.75, 10.25) heading north
  constexpr double radius = 6.75;
  for (int i = 0; i <= 12; ++i) {
    const double a = -std::numbers::pi / 2 + (std::numbers::pi / 2) * i / 12.0;
    turn.emplace_back(100 + radius * std::cos(a), 3.5 + radius + radius * std::sin(a));
  }
  auto lt = spec("LT", turn, {"T_out"});
  lt.turn = map::TurnDirection::left;
  lt.in_intersection = true;
  builder.add(std::move(l0));
  builder.add(std::move(l1));
  builder.add(std::move(r0));
  builder.add(std::move(r1));
  builder.add(spec("R2", straight({100, 0}, {200, 0}), {}));
  builder.add(std::move(lt));
  builder.add(spec("T_out", straight({106.75, 10.25}, {106.75, 110.25}), {}));
  return std::move(builder).build();
}

LateralMotion keep_lane() { return fixed_offset(0.0); }

LateralMotion fixed_offset(double offset_m) {
  return {[=](double) { return offset_m; }, [](double, double) { return 0.0; }};
}

LateralMotion ramp_lane_change(double t0, double duration, double width, double from) {
  constexpr double peak_yaw_rad = 10.0 * std::numbers::pi / 180.0;
  return {[=](double t) { return from + width * std::clamp((t - t0) / duration, 0.0, 1.0); },
          [=](double t, double) {
            const double tau = (t - t0) / duration;
            if (tau <= 0 || tau >= 1) return 0.0;
            return std::copysign(peak_yaw_rad * (1 - std::abs(2 * tau - 1)), width);
          }};
}

LateralMotion cosine_lane_change(double t0, double duration, double width) {
  return {[=](double t) {
            const double tau = std::clamp((t - t0) / duration, 0.0, 1.0);
            return width * 0.5 * (1 - std::cos(std::numbers::pi * tau));
          },
          [=](double t, double speed) {
            const double tau = (t - t0) / duration;
            if (tau <= 0 || tau >= 1 || speed <= 0) return 0.0;
            const double lateral_speed = width * 0.5 * std::numbers::pi / duration * std::sin(std::numbers::pi * tau);
            return std::atan2(lateral_speed, speed);
          }};
}

data::Track drive(const map::LaneGraph& graph, const DriveSpec& drive_spec) {
  std::vector<Point> line;
  for (const auto& id : drive_spec.lanes) {
    const auto index = graph.find(id);
    if (!index) throw MissingIdError("test drive: unknown lane " + id);
    for (const Point& p : graph.lane(*index).centerline)
      if (line.empty() || (p - line.back()).norm() > 1e-9) line.push_back(p);
  }
  const std::vector<double> arc = geometry::cumulative_arc_length(line);
  data::Track track;
  track.id = "car";
  track.type = data::ObjectType::agent;
  const int count = static_cast<int>(std::lround(drive_spec.duration_s * drive_spec.rate_hz)) + 1;
  for (int k = 0; k < count; ++k) {
    const double t = k / drive_spec.rate_hz;
    const double s = drive_spec.start_s_m + drive_spec.speed_mps * t;
    const double heading = geometry::heading_at(line, arc, s);
    const Point left(-std::sin(heading), std::cos(heading));
    const Point front = geometry::point_at(line, arc, s) + left * drive_spec.lateral.offset_m(t);
    const double yaw = heading + drive_spec.lateral.yaw_rad(t, drive_spec.speed_mps);
    const Point centre = front - drive_spec.half_length_m * Point(std::cos(yaw), std::sin(yaw));
    track.samples.push_back({drive_spec.t0_s + t, centre.x(), centre.y()});
  }
  return track;
}

data::Track with_noise(data::Track track, double sigma_m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_m);
  for (auto& s : track.samples) {
    s.x_m += noise(rng);
    s.y_m += noise(rng);
  }
  return track;
}

data::Track with_gap(data::Track track, double from_s, double to_s) {
  std::erase_if(track.samples, [&](const data::TrackSample& s) { return s.t_s >= from_s && s.t_s < to_s; });
  return track;
}

std::vector<data::Action> truth_with_lane_change(const data::Track& track, double t0_s, double duration_s,
                                                 data::Action change, data::Action otherwise) {
  std::vector<data::Action> truth;
  const auto& s = track.samples;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double dt = k > 0 ? s[k].t_s - s[k - 1].t_s : s[1].t_s - s[0].t_s;
    const double middle = s[k].t_s - 0.5 * dt - s.front().t_s;  // relative to the drive's t = 0
    truth.push_back(middle > t0_s && middle < t0_s + duration_s ? change : otherwise);
  }
  return truth;
}

int first_step(const std::vector<data::Action>& actions, data::Action a) {
  for (std::size_t k = 0; k < actions.size(); ++k)
    if (actions[k] == a) return static_cast<int>(k);
  return -1;
}

int last_step(const std::vector<data::Action>& actions, data::Action a) {
  for (std::size_t k = actions.size(); k-- > 0;)
    if (actions[k] == a) return static_cast<int>(k);
  return -1;
}

std::string config_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no ConfigError)";
}

}  // namespace actseq::test
