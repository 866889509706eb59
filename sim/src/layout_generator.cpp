// Layout generator: places junctions and roads for a family, draws lanes, turn-lane layouts, bays, lane drops and
// curves from the seed, writes every lane-to-lane connection explicitly (turn lanes are reached by real lane
// changes, never by netgenerate's split edges) and lists the entry-exit pairs the connections make reachable.
#include "actseq/sim/layout_generator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <random>
#include <set>

#include "actseq/core/error.hpp"
#include "actseq/map/geometry.hpp"

namespace actseq::sim {

namespace {

using geometry::Point;
using json = nlohmann::ordered_json;

constexpr double pi = std::numbers::pi;
constexpr double min_leg_gap_rad = 35.0 * pi / 180.0;  // legs closer than this would overlap at the junction

double deg(double degrees) { return degrees * pi / 180.0; }
Point direction(double angle_rad) { return {std::cos(angle_rad), std::sin(angle_rad)}; }
double heading(const Point& from, const Point& to) { return std::atan2(to.y() - from.y(), to.x() - from.x()); }

// One random stream; every draw of the generator goes through it in a fixed order (deterministic per seed).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) { return lo == hi ? lo : std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double in(const Range& r) { return uniform(r.min, r.max); }
  int integer(const Range& r) {
    return std::uniform_int_distribution<int>(static_cast<int>(r.min), static_cast<int>(r.max))(rng_);
  }
  bool chance(double p) { return uniform(0, 1) < p; }
  int sign() { return chance(0.5) ? 1 : -1; }

 private:
  std::mt19937_64 rng_;
};

enum class NodeKind { junction, fringe, lane_change };

struct NodeSpec {
  std::string id;
  Point at;
  NodeKind kind = NodeKind::fringe;
  bool signalised = false;
};

struct EdgeSpec {
  std::string id;
  std::size_t from = 0;
  std::size_t to = 0;
  int lanes = 1;
  double speed_ms = 13.89;
  int priority = 1;
  std::vector<Point> shape;  // from-node to to-node
};

struct Connection {
  std::size_t from_edge = 0;
  std::size_t to_edge = 0;
  int from_lane = 0;
  int to_lane = 0;
};

// Lane mapping where a road is split or a lane ends: lane i before continues as lane i + shift after (an added or
// dropped rightmost lane shifts the others); a lane mapped outside the next edge has no connection (it ends).
struct LaneChange {
  int shift = 0;
};

// Polyline helpers: arc length and the part between two distances along it.
double length_of(const std::vector<Point>& line) {
  double total = 0;
  for (std::size_t i = 1; i < line.size(); ++i) total += (line[i] - line[i - 1]).norm();
  return total;
}

Point point_at(const std::vector<Point>& line, double s) {
  for (std::size_t i = 1; i < line.size(); ++i) {
    const double piece = (line[i] - line[i - 1]).norm();
    if (s <= piece || i + 1 == line.size())
      return line[i - 1] + (line[i] - line[i - 1]) * std::clamp(s / std::max(piece, 1e-9), 0.0, 1.0);
    s -= piece;
  }
  return line.back();
}

std::vector<Point> part_of(const std::vector<Point>& line, double s0, double s1) {
  std::vector<Point> out{point_at(line, s0)};
  double s = 0;
  for (std::size_t i = 1; i + 1 < line.size(); ++i) {
    s += (line[i] - line[i - 1]).norm();
    if (s > s0 + 0.5 && s < s1 - 0.5) out.push_back(line[i]);
  }
  out.push_back(point_at(line, s1));
  return out;
}

// A road from a to b, straight or bent sideways by `offset` at its middle (quadratic Bezier, 12 pieces).
std::vector<Point> road_shape(const Point& a, const Point& b, double offset) {
  if (offset == 0) return {a, b};
  const Point chord = b - a;
  const Point normal = Point(-chord.y(), chord.x()).normalized();
  const Point control = (a + b) / 2 + normal * (2 * offset);  // the curve's midpoint lies `offset` off the chord
  std::vector<Point> line;
  for (int i = 0; i <= 12; ++i) {
    const double t = i / 12.0;
    line.push_back((1 - t) * (1 - t) * a + 2 * (1 - t) * t * control + t * t * b);
  }
  return line;
}

std::string xml_number(double x) { return fmt::format("{:.2f}", x); }

class LayoutBuilder {
 public:
  LayoutBuilder(const LayoutRecipe& recipe, std::uint64_t seed)
      : ranges_(recipe.ranges), family_(recipe.family), seed_(seed), draw_(seed) {
    curve_share_ = draw_.in(ranges_.curve_share);
    signal_share_ = draw_.in(ranges_.signal_share);
    dedicated_share_ = draw_.in(ranges_.dedicated_share);
    bay_share_ = draw_.in(ranges_.bay_share);
    drop_share_ = draw_.in(ranges_.drop_share);
    jitter_rad_ = deg(draw_.in(ranges_.angle_jitter_deg));
  }

  GeneratedLayout build() {
    switch (family_) {
      case LayoutFamily::priority_junction:
      case LayoutFamily::signal_junction:
        build_single_junction();
        break;
      case LayoutFamily::merge_road:
        build_merge_road();
        break;
      case LayoutFamily::junction_row:
        build_row();
        break;
      case LayoutFamily::junction_loop:
        build_loop();
        break;
    }
    connect_junctions();
    return finish();
  }

 private:
  // --- nodes and roads -------------------------------------------------------------------------------------------
  std::size_t add_node(NodeKind kind, const Point& at) {
    const char prefix = kind == NodeKind::junction ? 'J' : kind == NodeKind::fringe ? 'E' : 'M';
    const std::size_t index = nodes_.size();
    std::size_t& count = kind == NodeKind::junction ? junction_count_
                         : kind == NodeKind::fringe ? fringe_count_
                                                    : mid_count_;
    nodes_.push_back({fmt::format("{}{}", prefix, count++), at, kind, false});
    if (kind == NodeKind::junction) nodes_.back().signalised = draw_.chance(signal_share_);
    return index;
  }

  std::size_t add_edge(std::size_t from, std::size_t to, int lanes, double speed_ms, int priority,
                       std::vector<Point> shape) {
    edges_.push_back(
        {fmt::format("{}-{}", nodes_[from].id, nodes_[to].id), from, to, lanes, speed_ms, priority, std::move(shape)});
    return edges_.size() - 1;
  }

  void connect_straight(std::size_t in, std::size_t out, const LaneChange& change) {
    for (int lane = 0; lane < edges_[in].lanes; ++lane) {
      const int to = lane + change.shift;
      if (to >= 0 && to < edges_[out].lanes) connections_.push_back({in, out, lane, to});
    }
  }

  double draw_curve_offset(double length) {
    if (!draw_.chance(curve_share_)) return 0;
    ++curved_roads_;
    return draw_.sign() * std::min(draw_.in(ranges_.curve_offset_m), 0.2 * length);
  }

  // The feature a road end at a junction gets: a bay on the approach (+1 lane before the junction) and / or a lane
  // drop after leaving it (the exit's leftmost or rightmost lane ends).
  struct EndFeatures {
    bool bay = false;
    bool bay_right = false;
    bool drop = false;
    bool drop_right = false;
    double distance_m = 0;  // from the junction to the split node
  };
  EndFeatures draw_end(bool at_junction, int approach_lanes, int exit_lanes) {
    EndFeatures f;
    if (!at_junction) return f;
    f.bay = approach_lanes < 4 && draw_.chance(bay_share_);
    f.bay_right = draw_.chance(0.3);  // mostly left-turn bays
    f.drop = exit_lanes >= 2 && draw_.chance(drop_share_);
    f.drop_right = draw_.chance(0.5);
    f.distance_m = draw_.uniform(45, 70);
    return f;
  }

  // A two-way road from a to b: lanes drawn per direction, bays and drops at junction ends (split nodes), one edge
  // per direction and piece. Road priority 2 marks the main road of an unsignalised junction.
  void add_road(std::size_t a, std::size_t b, int priority, double curve_offset) {
    const std::vector<Point> line = road_shape(nodes_[a].at, nodes_[b].at, curve_offset);
    const double length = length_of(line);
    const double speed_ms = draw_.in(ranges_.speed_kmh) / 3.6;
    const int lanes_ab = draw_.integer(ranges_.lanes);
    const int lanes_ba = draw_.integer(ranges_.lanes);
    // At end a: the b->a approach may get a bay, the a->b exit may drop a lane; at end b the other way round.
    EndFeatures end_a = draw_end(nodes_[a].kind == NodeKind::junction, lanes_ba, lanes_ab);
    EndFeatures end_b = draw_end(nodes_[b].kind == NodeKind::junction, lanes_ab, lanes_ba);
    // A road too short for its features keeps those of end a, or none (30 m left between split nodes).
    if (end_a.distance_m + 30 > length) end_a = EndFeatures{};
    if (end_a.distance_m + end_b.distance_m + 30 > length) end_b = EndFeatures{};
    const bool split_a = end_a.bay || end_a.drop;
    const bool split_b = end_b.bay || end_b.drop;

    // Pieces from a to b: [a, ma], [ma, mb], [mb, b] (only the split ones exist).
    std::vector<std::size_t> chain{a};
    std::vector<double> at_s{0};
    if (split_a) {
      chain.push_back(add_node(NodeKind::lane_change, point_at(line, end_a.distance_m)));
      at_s.push_back(end_a.distance_m);
    }
    if (split_b) {
      chain.push_back(add_node(NodeKind::lane_change, point_at(line, length - end_b.distance_m)));
      at_s.push_back(length - end_b.distance_m);
    }
    chain.push_back(b);
    at_s.push_back(length);
    const std::size_t pieces = chain.size() - 1;

    // Lanes per piece, a->b: the exit of a keeps its lanes up to the drop, the approach to b gains the bay.
    const auto lanes_along = [&](int base, const EndFeatures& leaving, const EndFeatures& arriving, bool split_leave,
                                 bool split_arrive) {
      std::vector<int> lanes(pieces, base - (leaving.drop ? 1 : 0));
      if (split_leave) lanes.front() = base;
      if (split_arrive && arriving.bay) lanes.back() += 1;
      return lanes;
    };
    const std::vector<int> ab = lanes_along(lanes_ab, end_a, end_b, split_a, split_b);
    std::vector<int> ba = lanes_along(lanes_ba, end_b, end_a, split_b, split_a);  // pieces counted from b
    std::reverse(ba.begin(), ba.end());                                           // now counted from a

    std::vector<std::size_t> forward;
    std::vector<std::size_t> backward;  // backward[i] runs chain[i+1] -> chain[i]
    for (std::size_t i = 0; i < pieces; ++i) {
      const std::vector<Point> piece = part_of(line, at_s[i], at_s[i + 1]);
      forward.push_back(add_edge(chain[i], chain[i + 1], ab[i], speed_ms, priority, piece));
      std::vector<Point> reversed(piece.rbegin(), piece.rend());
      backward.push_back(add_edge(chain[i + 1], chain[i], ba[i], speed_ms, priority, std::move(reversed)));
    }
    // Split-node connections: lanes carried straight on, a dropped lane has none, a bay lane is reached by a lane
    // change only.
    for (std::size_t i = 0; i + 1 < pieces; ++i) {
      const bool near_a = split_a && i == 0;
      const EndFeatures& end = near_a ? end_a : end_b;
      // forward (a->b) at this node: leaving a near a (drop of end_a), arriving at b near b (bay of end_b)
      const LaneChange drop{end.drop && end.drop_right ? -1 : 0};
      const LaneChange bay{end.bay && end.bay_right ? 1 : 0};
      connect_straight(forward[i], forward[i + 1], near_a ? drop : bay);
      connect_straight(backward[i + 1], backward[i], near_a ? bay : drop);
    }
    note_end(end_a, split_a, edges_[backward.front()]);
    note_end(end_b, split_b, edges_[forward.back()]);
    ++roads_;
  }

  void note_end(const EndFeatures& end, bool split, const EdgeSpec& approach) {
    if (!split) return;
    if (end.bay) {
      bays_.push_back({{"edge", approach.id}, {"side", end.bay_right ? "right" : "left"}});
      bay_edges_.insert(approach.id);
    }
    if (end.drop) ++lane_drops_;
  }

  // Angles for `count` legs around a junction: the even spread turned by `offset`, each off by up to the jitter,
  // never closer than min_leg_gap_rad to each other or to the `taken` headings.
  std::vector<double> leg_angles(std::size_t count, double offset, double spread, const std::vector<double>& taken) {
    std::vector<double> out;
    for (std::size_t i = 0; i < count; ++i) {
      const double base = offset + spread * static_cast<double>(i);
      double angle = base;
      for (int attempt = 0; attempt < 20; ++attempt) {
        const double candidate = base + draw_.uniform(-jitter_rad_, jitter_rad_);
        if (clear_of(candidate, taken) && clear_of(candidate, out)) {
          angle = candidate;
          break;
        }
      }
      out.push_back(angle);
    }
    return out;
  }
  static bool clear_of(double angle, const std::vector<double>& others) {
    return std::all_of(others.begin(), others.end(),
                       [&](double other) { return std::abs(geometry::wrap_angle(angle - other)) >= min_leg_gap_rad; });
  }

  // --- families --------------------------------------------------------------------------------------------------
  void build_single_junction() {
    const std::size_t centre = add_node(NodeKind::junction, {0, 0});
    const auto legs = static_cast<std::size_t>(draw_.integer(ranges_.legs));
    const std::vector<double> angles =
        leg_angles(legs, draw_.uniform(0, 2 * pi), 2 * pi / static_cast<double>(legs), {});
    // The main road (priority) is the pair of legs closest to a straight line.
    std::pair<std::size_t, std::size_t> main{0, 1};
    double best = 0;
    for (std::size_t i = 0; i < legs; ++i)
      for (std::size_t j = i + 1; j < legs; ++j)
        if (const double d = std::abs(geometry::wrap_angle(angles[i] - angles[j])); d > best) {
          best = d;
          main = {i, j};
        }
    junctions_.push_back({{"id", nodes_[centre].id}, {"legs", legs}, {"signalised", nodes_[centre].signalised}});
    for (std::size_t i = 0; i < legs; ++i) {
      const double length = draw_.in(ranges_.leg_length_m);
      const std::size_t end = add_node(NodeKind::fringe, direction(angles[i]) * length);
      add_road(end, centre, i == main.first || i == main.second ? 2 : 1, draw_curve_offset(length));
    }
  }

  // Side roads of a junction of a row or loop, at uneven angles (around `bases`) clear of the roads it already has.
  void add_side_roads(std::size_t junction, const std::vector<double>& taken, const std::vector<double>& bases) {
    const std::size_t count = bases.size();
    std::vector<double> angles;
    std::vector<double> blocked = taken;
    for (const double base : bases) {
      const double angle = leg_angles(1, base, 0, blocked).front();
      angles.push_back(angle);
      blocked.push_back(angle);
    }
    for (const double angle : angles) {
      const double length = draw_.in(ranges_.leg_length_m);
      const std::size_t end = add_node(NodeKind::fringe, nodes_[junction].at + direction(angle) * length);
      add_road(end, junction, 1, draw_curve_offset(length));
    }
    junctions_.push_back(
        {{"id", nodes_[junction].id}, {"legs", taken.size() + count}, {"signalised", nodes_[junction].signalised}});
  }

  void build_row() {
    const auto count = static_cast<std::size_t>(draw_.integer(ranges_.junctions));
    double h = draw_.uniform(0, 2 * pi);
    std::vector<std::size_t> row{add_node(NodeKind::junction, {0, 0})};
    std::vector<double> headings{h};
    for (std::size_t i = 1; i < count; ++i) {
      h += deg(draw_.uniform(-15, 15));
      headings.push_back(h);
      row.push_back(
          add_node(NodeKind::junction, nodes_[row.back()].at + direction(h) * draw_.in(ranges_.leg_length_m)));
    }
    // Both ends of the row continue as roads to the network's edge.
    const double back = headings.front() + pi + deg(draw_.uniform(-15, 15));
    const double ahead = headings.back() + deg(draw_.uniform(-15, 15));
    const std::size_t first_end =
        add_node(NodeKind::fringe, nodes_[row.front()].at + direction(back) * draw_.in(ranges_.leg_length_m));
    const std::size_t last_end =
        add_node(NodeKind::fringe, nodes_[row.back()].at + direction(ahead) * draw_.in(ranges_.leg_length_m));
    add_road(first_end, row.front(), 2, 0);
    for (std::size_t i = 0; i + 1 < count; ++i)
      add_road(row[i], row[i + 1], 2, draw_curve_offset((nodes_[row[i + 1]].at - nodes_[row[i]].at).norm()));
    add_road(row.back(), last_end, 2, 0);
    for (std::size_t i = 0; i < count; ++i) {
      const double in = i == 0 ? back : headings[i] + pi;
      const double out = i + 1 == count ? ahead : headings[i + 1];
      // One side road goes off to the left or the right (drawn per junction), two to both sides.
      const double left = out + pi / 2;
      std::vector<double> bases{draw_.chance(0.5) ? left : left + pi};
      if (draw_.integer(ranges_.side_roads) == 2) bases = {left, left + pi};
      add_side_roads(row[i], {in, out}, bases);
    }
  }

  void build_loop() {
    const auto count = static_cast<std::size_t>(draw_.integer(ranges_.junctions));
    const double step = 2 * pi / static_cast<double>(count);
    const double radius = draw_.in(ranges_.leg_length_m) / (2 * std::sin(step / 2));
    const double offset = draw_.uniform(0, 2 * pi);
    std::vector<std::size_t> ring;
    std::vector<double> bearing;
    for (std::size_t i = 0; i < count; ++i) {
      bearing.push_back(offset + step * static_cast<double>(i) + draw_.uniform(-0.15, 0.15) * step);
      ring.push_back(add_node(NodeKind::junction, direction(bearing.back()) * radius * draw_.uniform(0.85, 1.15)));
    }
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t a = ring[i];
      const std::size_t b = ring[(i + 1) % count];
      // Curved ring roads bend outwards, never into the loop.
      const double chord = (nodes_[b].at - nodes_[a].at).norm();
      add_road(a, b, 2, -std::abs(draw_curve_offset(chord)));
    }
    for (std::size_t i = 0; i < count; ++i) {
      const Point at = nodes_[ring[i]].at;
      const double to_previous = heading(at, nodes_[ring[(i + count - 1) % count]].at);
      const double to_next = heading(at, nodes_[ring[(i + 1) % count]].at);
      // Spokes leave outwards: one along the bearing, two spread 40-60 degrees to either side of it.
      std::vector<double> bases{bearing[i]};
      if (draw_.integer(ranges_.side_roads) == 2)
        bases = {bearing[i] - deg(draw_.uniform(40, 60)), bearing[i] + deg(draw_.uniform(40, 60))};
      add_side_roads(ring[i], {to_previous, to_next}, bases);
    }
  }

  // A one-way road (lanes drawn once) through events, the first an on-ramp, the last an off-ramp: on-ramps (the ramp
  // lane runs on as an acceleration lane that ends, so ramp traffic changes left), off-ramps (from the rightmost lane),
  // lane drops and added lanes.
  void build_merge_road() {
    const auto events = static_cast<std::size_t>(draw_.integer(ranges_.events));
    const double speed_ms = draw_.in(ranges_.speed_kmh) / 3.6;
    const double ramp_speed_ms = std::min(speed_ms, 50 / 3.6);
    int lanes = draw_.integer(ranges_.lanes);
    double h = draw_.uniform(0, 2 * pi);
    std::size_t node = add_node(NodeKind::fringe, {0, 0});
    std::optional<std::size_t> in_edge;
    LaneChange pending;  // how the next edge's lanes follow in_edge's
    const auto advance = [&](NodeKind kind, double length, int new_lanes) {
      h += deg(draw_.uniform(-12, 12));
      const std::size_t next = add_node(kind, nodes_[node].at + direction(h) * length);
      const std::size_t edge = add_edge(node, next, new_lanes, speed_ms, 2,
                                        road_shape(nodes_[node].at, nodes_[next].at, draw_curve_offset(length)));
      if (in_edge) connect_straight(*in_edge, edge, pending);
      in_edge = edge;
      node = next;
      pending = LaneChange{};
      return edge;
    };
    advance(NodeKind::lane_change, draw_.in(ranges_.leg_length_m), lanes);
    json kinds = json::array();
    for (std::size_t e = 0; e < events; ++e) {
      std::vector<std::string> possible{"on_ramp", "off_ramp"};
      if (lanes >= 2) possible.emplace_back("lane_drop");
      if (lanes <= 3) possible.emplace_back("lane_add");
      if (lanes >= 4) possible.erase(possible.begin());  // no acceleration lane beside four lanes
      std::string kind =
          possible[static_cast<std::size_t>(draw_.integer({0, static_cast<double>(possible.size() - 1)}))];
      // Every road has traffic joining and leaving: it opens with an on-ramp and closes with an off-ramp.
      if (e == 0 && lanes < 4) kind = "on_ramp";
      if (e + 1 == events && e > 0) kind = "off_ramp";
      kinds.push_back(kind);
      const double length = draw_.in(ranges_.leg_length_m);
      // The ramp meets the road at 20-35 degrees on the right, 120-200 m long.
      const double ramp_angle = deg(draw_.uniform(20, 35));
      const double ramp_length = draw_.uniform(120, 200);
      const Point here = nodes_[node].at;
      if (kind == "on_ramp") {
        const std::size_t start = add_node(NodeKind::fringe, here - direction(h + ramp_angle) * ramp_length);
        const std::size_t ramp = add_edge(start, node, 1, ramp_speed_ms, 1, {nodes_[start].at, here});
        pending = {1};  // the ramp lane becomes lane 0 after the merge point
        const std::size_t accel = advance(NodeKind::lane_change, draw_.uniform(100, 160), lanes + 1);
        connections_.push_back({ramp, accel, 0, 0});
        pending = {-1};  // the acceleration lane ends
        advance(NodeKind::lane_change, length, lanes);
        ++on_ramps_;
      } else if (kind == "off_ramp") {
        const std::size_t end = add_node(NodeKind::fringe, here + direction(h - ramp_angle) * ramp_length);
        const std::size_t ramp = add_edge(node, end, 1, ramp_speed_ms, 1, {here, nodes_[end].at});
        connections_.push_back({*in_edge, ramp, 0, 0});  // only from the rightmost lane
        advance(NodeKind::lane_change, length, lanes);
        ++off_ramps_;
      } else if (kind == "lane_drop") {
        const bool right = draw_.chance(0.5);
        pending = {right ? -1 : 0};
        lanes -= 1;
        advance(NodeKind::lane_change, length, lanes);
        ++lane_drops_;
      } else {
        const bool right = draw_.chance(0.5);
        pending = {right ? 1 : 0};
        lanes += 1;
        advance(NodeKind::lane_change, length, lanes);
      }
    }
    // The last node is the road's end.
    nodes_[node].kind = NodeKind::fringe;
    nodes_[node].id = fmt::format("E{}", fringe_count_++);
    for (EdgeSpec& edge : edges_)
      if (edge.to == node) edge.id = fmt::format("{}-{}", nodes_[edge.from].id, nodes_[node].id);
    events_ = std::move(kinds);
    ++roads_;
  }

  // --- junction connections --------------------------------------------------------------------------------------
  // Every approach connects to every road but its own: targets sorted right to left by turn angle get monotone
  // blocks of lanes (no crossing inside the junction). Dedicated: one block per target, spare lanes to the
  // straightest one; shared: the straightest target's block spreads over its neighbours' border lanes.
  void connect_junctions() {
    for (std::size_t n = 0; n < nodes_.size(); ++n) {
      if (nodes_[n].kind != NodeKind::junction) continue;
      for (std::size_t in = 0; in < edges_.size(); ++in) {
        if (edges_[in].to != n) continue;
        connect_approach(in);
      }
    }
  }

  double turn_angle(std::size_t in, std::size_t out) const {
    const auto& a = edges_[in].shape;
    const auto& b = edges_[out].shape;
    return geometry::wrap_angle(heading(b[0], b[1]) - heading(a[a.size() - 2], a.back()));
  }

  void connect_approach(std::size_t in) {
    const EdgeSpec& edge = edges_[in];
    std::vector<std::size_t> targets;
    for (std::size_t out = 0; out < edges_.size(); ++out)
      if (edges_[out].from == edge.to && edges_[out].to != edge.from) targets.push_back(out);
    std::sort(targets.begin(), targets.end(),
              [&](std::size_t x, std::size_t y) { return turn_angle(in, x) < turn_angle(in, y); });
    const int lanes = edge.lanes;
    const auto k = static_cast<int>(targets.size());
    int straight = 0;
    for (int t = 1; t < k; ++t)
      if (std::abs(turn_angle(in, targets[t])) < std::abs(turn_angle(in, targets[straight]))) straight = t;

    std::string layout = "single";
    std::vector<int> first(k);
    std::vector<int> last(k);
    if (lanes >= k) {
      for (int t = 0; t < k; ++t) first[t] = last[t] = t + (t > straight ? lanes - k : 0);
      last[straight] = first[straight] + lanes - k;
    } else {
      for (int t = 0; t < k; ++t) first[t] = last[t] = t * lanes / k;
    }
    if (lanes > 1) {
      // A bay exists to be a dedicated lane; other approaches draw their layout.
      const bool dedicated = bay_edges_.contains(edge.id) || draw_.chance(dedicated_share_);
      layout = dedicated ? "dedicated" : "shared";
      if (!dedicated) {
        for (int t = 0; t < straight; ++t) first[t + 1] = std::min(first[t + 1], last[t]);
        for (int t = k - 1; t > straight; --t) last[t - 1] = std::max(last[t - 1], first[t]);
      }
    }
    for (int t = 0; t < k; ++t) {
      const int out_lanes = edges_[targets[t]].lanes;
      const int block = last[t] - first[t] + 1;
      for (int lane = first[t]; lane <= last[t]; ++lane) {
        const int j = lane - first[t];
        int to = 0;
        if (t < straight)
          to = std::min(j, out_lanes - 1);  // right turns into the rightmost lanes
        else if (t > straight)
          to = std::max(0, out_lanes - 1 - (last[t] - lane));  // left turns into the leftmost lanes
        else
          to = block <= out_lanes ? j : j * out_lanes / block;
        connections_.push_back({in, targets[t], lane, to});
      }
    }
    approaches_.push_back({{"edge", edge.id}, {"lanes", lanes}, {"targets", k}, {"layout", layout}});
  }

  // --- demand and output -----------------------------------------------------------------------------------------
  std::vector<LayoutFlow> flows() {
    std::vector<std::vector<std::size_t>> next(edges_.size());
    for (const Connection& c : connections_) next[c.from_edge].push_back(c.to_edge);
    std::vector<LayoutFlow> out;
    for (std::size_t entry = 0; entry < edges_.size(); ++entry) {
      if (nodes_[edges_[entry].from].kind != NodeKind::fringe) continue;
      std::vector<bool> seen(edges_.size(), false);
      std::deque<std::size_t> queue{entry};
      seen[entry] = true;
      while (!queue.empty()) {
        const std::size_t e = queue.front();
        queue.pop_front();
        for (const std::size_t n : next[e])
          if (!seen[n]) {
            seen[n] = true;
            queue.push_back(n);
          }
      }
      std::vector<std::size_t> exits;
      for (std::size_t e = 0; e < edges_.size(); ++e)
        if (seen[e] && nodes_[edges_[e].to].kind == NodeKind::fringe && edges_[e].to != edges_[entry].from)
          exits.push_back(e);
      if (exits.empty()) throw InternalError(fmt::format("layout: entry {} reaches no exit", edges_[entry].id));
      const double rate = draw_.in(ranges_.entry_vehicles_per_hour) / static_cast<double>(exits.size());
      for (const std::size_t e : exits) out.push_back({edges_[entry].id, edges_[e].id, rate});
    }
    return out;
  }

  GeneratedLayout finish() {
    GeneratedLayout layout;
    layout.flows = flows();
    layout.nodes_xml = "<nodes>\n";
    for (const NodeSpec& node : nodes_) {
      const char* type = node.kind == NodeKind::junction && node.signalised ? "traffic_light" : "priority";
      layout.nodes_xml += fmt::format("  <node id=\"{}\" x=\"{}\" y=\"{}\" type=\"{}\"/>\n", node.id,
                                      xml_number(node.at.x()), xml_number(node.at.y()), type);
    }
    layout.nodes_xml += "</nodes>\n";
    layout.edges_xml = "<edges>\n";
    for (const EdgeSpec& edge : edges_) {
      layout.edges_xml +=
          fmt::format("  <edge id=\"{}\" from=\"{}\" to=\"{}\" numLanes=\"{}\" speed=\"{}\" priority=\"{}\"", edge.id,
                      nodes_[edge.from].id, nodes_[edge.to].id, edge.lanes, xml_number(edge.speed_ms), edge.priority);
      if (edge.shape.size() > 2) {
        std::string shape;
        for (const Point& p : edge.shape)
          shape += fmt::format("{}{},{}", shape.empty() ? "" : " ", xml_number(p.x()), xml_number(p.y()));
        layout.edges_xml += fmt::format(" shape=\"{}\"", shape);
      }
      layout.edges_xml += "/>\n";
    }
    layout.edges_xml += "</edges>\n";
    layout.connections_xml = "<connections>\n";
    for (const Connection& c : connections_)
      layout.connections_xml += fmt::format("  <connection from=\"{}\" to=\"{}\" fromLane=\"{}\" toLane=\"{}\"/>\n",
                                            edges_[c.from_edge].id, edges_[c.to_edge].id, c.from_lane, c.to_lane);
    layout.connections_xml += "</connections>\n";

    std::size_t signalised = 0;
    for (const NodeSpec& node : nodes_) signalised += node.kind == NodeKind::junction && node.signalised;
    json d = {{"family", std::string(to_string(family_))},
              {"layout_seed", seed_},
              {"junctions", junctions_},
              {"signalised_junctions", signalised},
              {"roads", roads_},
              {"edges", edges_.size()},
              {"curved_roads", curved_roads_},
              {"approaches", approaches_},
              {"bays", bays_},
              {"lane_drops", lane_drops_},
              {"on_ramps", on_ramps_},
              {"off_ramps", off_ramps_},
              {"events", events_},
              {"entry_exit_pairs", layout.flows.size()},
              {"shares",
               {{"curve", curve_share_},
                {"signal", signal_share_},
                {"dedicated", dedicated_share_},
                {"bay", bay_share_},
                {"drop", drop_share_}}},
              {"angle_jitter_deg", jitter_rad_ * 180 / pi}};
    layout.description_json = d.dump();
    return layout;
  }

  const LayoutRanges& ranges_;
  LayoutFamily family_;
  std::uint64_t seed_;
  Draw draw_;
  double curve_share_ = 0;
  double signal_share_ = 0;
  double dedicated_share_ = 0;
  double bay_share_ = 0;
  double drop_share_ = 0;
  double jitter_rad_ = 0;

  std::vector<NodeSpec> nodes_;
  std::vector<EdgeSpec> edges_;
  std::vector<Connection> connections_;
  std::size_t junction_count_ = 0;
  std::size_t fringe_count_ = 0;
  std::size_t mid_count_ = 0;
  std::set<std::string, std::less<>> bay_edges_;

  json junctions_ = json::array();
  json approaches_ = json::array();
  json bays_ = json::array();
  json events_ = json::array();
  std::size_t roads_ = 0;
  std::size_t curved_roads_ = 0;
  std::size_t lane_drops_ = 0;
  std::size_t on_ramps_ = 0;
  std::size_t off_ramps_ = 0;
};

}  // namespace

GeneratedLayout generate_layout(const LayoutRecipe& recipe, std::uint64_t seed) {
  return LayoutBuilder(recipe, seed).build();
}

}  // namespace actseq::sim
