// Drawing a sample's input layers (conventions in raster.hpp) and the per-dataset cache of lane graphs.
#include "actseq/predictor/raster.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <numbers>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/map/readers.hpp"

namespace actseq::predictor {

namespace {

// Below this speed the velocity's direction is noise; below this displacement so is the track's.
constexpr double kMinHeadingSpeedMps = 0.5;
constexpr double kMinHeadingDisplacementM = 0.5;
// A standing target takes the direction of the nearest lane within this distance (the labeler's candidate radius).
constexpr double kHeadingLaneRadiusM = 5.0;
// Centerlines are walked in steps of at most this many pixels, so a 1 px line has no gaps.
constexpr double kLineStepPx = 0.5;
// Lane-change boundaries lie up to half a lane beside a centerline: lanes this much beyond the square are queried too.
constexpr double kBoundaryMarginM = 4.0;

// Map-frame offsets (relative to the origin) -> fractional pixel coordinates (column u, row w).
struct PixelTransform {
  double cos_a = 1;
  double sin_a = 0;
  double pixels_per_metre = 1;
  double half_px = 0;     // resolution / 2
  double origin_row = 0;  // resolution / 2 + the forward offset in pixels: the target's row

  double column(double x, double y) const { return (cos_a * x - sin_a * y) * pixels_per_metre + half_px; }
  double row(double x, double y) const { return origin_row - (sin_a * x + cos_a * y) * pixels_per_metre; }
  double rotated_x(double x, double y) const { return cos_a * x - sin_a * y; }
  double rotated_y(double x, double y) const { return sin_a * x + cos_a * y; }
};

// Liang-Barsky: clips the segment to [0, size] x [0, size]; false when nothing of it is inside.
bool clip_to_square(double& u0, double& w0, double& u1, double& w1, double size) {
  double t0 = 0;
  double t1 = 1;
  const double du = u1 - u0;
  const double dw = w1 - w0;
  const std::array<double, 4> p = {-du, du, -dw, dw};
  const std::array<double, 4> q = {u0, size - u0, w0, size - w0};
  for (std::size_t k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return false;  // parallel to this edge and outside it
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  const double start_u = u0;
  const double start_w = w0;
  u0 = start_u + t0 * du;
  w0 = start_w + t0 * dw;
  u1 = start_u + t1 * du;
  w1 = start_w + t1 * dw;
  return true;
}

// Sets to `value` every pixel the segment passes through, walked in sub-pixel steps (already clipped to the square).
void draw_segment(float* layer, int resolution, double u0, double w0, double u1, double w1, float value = 1.0F) {
  const double length = std::hypot(u1 - u0, w1 - w0);
  const auto steps = static_cast<int>(std::ceil(length / kLineStepPx));
  const int last = resolution - 1;
  for (int i = 0; i <= steps; ++i) {
    const double t = steps == 0 ? 0.0 : static_cast<double>(i) / steps;
    // A clipped end lies on the far border (u == resolution): it belongs to the last pixel.
    const int col = std::min(last, static_cast<int>(u0 + t * (u1 - u0)));
    const int row = std::min(last, static_cast<int>(w0 + t * (w1 - w0)));
    layer[static_cast<std::size_t>(row) * static_cast<std::size_t>(resolution) + static_cast<std::size_t>(col)] = value;
  }
}

// Clips a segment in pixel coordinates to the square and draws it (nothing when it lies outside).
void draw_clipped(float* layer, int resolution, double u0, double w0, double u1, double w1, float value = 1.0F) {
  if (clip_to_square(u0, w0, u1, w1, resolution)) draw_segment(layer, resolution, u0, w0, u1, w1, value);
}

// Draws a lane's centerline (map frame, relative to the origin) into `layer` with `value`.
void draw_centerline(float* layer, int resolution, const PixelTransform& transform, const map::Lane& lane,
                     const geometry::Point& origin, float value) {
  const std::vector<geometry::Point>& line = lane.centerline;
  for (std::size_t k = 1; k < line.size(); ++k) {
    const geometry::Point a = line[k - 1] - origin;
    const geometry::Point b = line[k] - origin;
    draw_clipped(layer, resolution, transform.column(a.x(), a.y()), transform.row(a.x(), a.y()),
                 transform.column(b.x(), b.y()), transform.row(b.x(), b.y()), value);
  }
}

// The movements a lane makes or leads to (raster.hpp, "turn left, turn straight, turn right").
struct Movements {
  bool left = false;
  bool straight = false;
  bool right = false;
};
bool is_junction_lane(const map::Lane& lane) { return lane.in_intersection || lane.turn != map::TurnDirection::none; }
void add_movement(Movements& movements, map::TurnDirection turn) {
  switch (turn) {
    case map::TurnDirection::none:
      movements.straight = true;
      break;
    case map::TurnDirection::left:
    case map::TurnDirection::uturn:
      movements.left = true;
      break;
    case map::TurnDirection::right:
      movements.right = true;
      break;
  }
}
Movements movements_of(const map::LaneGraph& lanes, const map::Lane& lane) {
  Movements movements;
  if (is_junction_lane(lane)) {
    add_movement(movements, lane.turn);
    return movements;
  }
  for (const map::LaneIndex next : lane.successors) {
    const map::Lane& successor = lanes.lane(next);
    if (is_junction_lane(successor)) add_movement(movements, successor.turn);
  }
  return movements;
}

// Draws the lane's boundary on one side (+1 left, -1 right of its driving direction): every centerline segment
// shifted by half the lane's width along its normal.
void draw_side_boundary(float* layer, int resolution, const PixelTransform& transform, const map::Lane& lane,
                        const geometry::Point& origin, double side) {
  const std::vector<geometry::Point>& line = lane.centerline;
  for (std::size_t k = 1; k < line.size(); ++k) {
    const geometry::Point along = line[k] - line[k - 1];
    const double length = along.norm();
    if (length == 0) continue;
    const geometry::Point shift = geometry::Point(-along.y(), along.x()) * (side * lane.width_m / 2 / length);
    const geometry::Point a = line[k - 1] - origin + shift;
    const geometry::Point b = line[k] - origin + shift;
    draw_clipped(layer, resolution, transform.column(a.x(), a.y()), transform.row(a.x(), a.y()),
                 transform.column(b.x(), b.y()), transform.row(b.x(), b.y()));
  }
}

// The direction layers of one lane: each centerline segment drawn with its unit direction in the raster frame.
void draw_direction(float* layer_x, float* layer_y, int resolution, const PixelTransform& transform,
                    const map::Lane& lane, const geometry::Point& origin) {
  const std::vector<geometry::Point>& line = lane.centerline;
  for (std::size_t k = 1; k < line.size(); ++k) {
    const geometry::Point along = line[k] - line[k - 1];
    const double length = along.norm();
    if (length == 0) continue;
    const auto dir_x = static_cast<float>(transform.rotated_x(along.x(), along.y()) / length);
    const auto dir_y = static_cast<float>(transform.rotated_y(along.x(), along.y()) / length);
    const geometry::Point a = line[k - 1] - origin;
    const geometry::Point b = line[k] - origin;
    const double u0 = transform.column(a.x(), a.y());
    const double w0 = transform.row(a.x(), a.y());
    const double u1 = transform.column(b.x(), b.y());
    const double w1 = transform.row(b.x(), b.y());
    draw_clipped(layer_x, resolution, u0, w0, u1, w1, dir_x);
    draw_clipped(layer_y, resolution, u0, w0, u1, w1, dir_y);
  }
}

void check_sample(const data::Sample& sample) {
  if (sample.target >= sample.agents.size())
    throw InputError(fmt::format("sample {}: target index {} out of range ({} agents)", data::sample_id(sample),
                                 sample.target, sample.agents.size()));
  for (const data::AgentHistory& agent : sample.agents)
    if (agent.observed.size() != raster_observed_steps)
      throw InputError(fmt::format("sample {}: agent {} has {} observed steps, the raster needs {}",
                                   data::sample_id(sample), agent.id, agent.observed.size(), raster_observed_steps));
}

}  // namespace

std::string_view to_string(RasterChannel channel) {
  switch (channel) {
    case RasterChannel::lanes:
      return "lanes";
    case RasterChannel::target:
      return "target";
    case RasterChannel::target_vx:
      return "target vx";
    case RasterChannel::target_vy:
      return "target vy";
    case RasterChannel::others:
      return "others";
    case RasterChannel::others_vx:
      return "others vx";
    case RasterChannel::others_vy:
      return "others vy";
    case RasterChannel::lane_direction_x:
      return "lane direction x";
    case RasterChannel::lane_direction_y:
      return "lane direction y";
    case RasterChannel::turn_left:
      return "turn left";
    case RasterChannel::turn_straight:
      return "turn straight";
    case RasterChannel::turn_right:
      return "turn right";
    case RasterChannel::lane_change:
      return "lane change";
    case RasterChannel::traffic_light:
      return "traffic light";
  }
  return "?";
}

void RasterSpec::validate() const {
  if (resolution_px < 8 || resolution_px > 512)
    throw ConfigError(fmt::format("raster.resolution_px must be in 8..512 (got {})", resolution_px));
  if (!std::isfinite(extent_m) || extent_m <= 0)
    throw ConfigError(fmt::format("raster.extent_m must be finite and > 0 (got {})", extent_m));
  if (!std::isfinite(velocity_scale_mps) || velocity_scale_mps <= 0)
    throw ConfigError(fmt::format("raster.velocity_scale_mps must be finite and > 0 (got {})", velocity_scale_mps));
  if (!std::isfinite(forward_offset_m) || forward_offset_m < 0 || forward_offset_m >= extent_m / 2)
    throw ConfigError(fmt::format("raster.forward_offset_m must be in [0, extent_m / 2 = {}) (got {})", extent_m / 2,
                                  forward_offset_m));
}

std::size_t RasterSpec::pixels_per_layer() const {
  const auto side = static_cast<std::size_t>(resolution_px);
  return side * side;
}
std::size_t RasterSpec::channels_per_frame() const {
  return paper_channels_per_frame + (lane_layers.direction ? 2 : 0) + (lane_layers.turns ? 3 : 0) +
         (lane_layers.lane_change ? 1 : 0) + (lane_layers.traffic_lights ? 1 : 0);
}

bool RasterSpec::has_channel(RasterChannel channel) const {
  switch (channel) {
    case RasterChannel::lane_direction_x:
    case RasterChannel::lane_direction_y:
      return lane_layers.direction;
    case RasterChannel::turn_left:
    case RasterChannel::turn_straight:
    case RasterChannel::turn_right:
      return lane_layers.turns;
    case RasterChannel::lane_change:
      return lane_layers.lane_change;
    case RasterChannel::traffic_light:
      return lane_layers.traffic_lights;
    default:
      return true;  // the paper's 7
  }
}

std::vector<RasterChannel> RasterSpec::channels() const {
  std::vector<RasterChannel> result;
  for (auto k = 0; k <= static_cast<int>(RasterChannel::traffic_light); ++k) {
    const auto channel = static_cast<RasterChannel>(k);
    if (has_channel(channel)) result.push_back(channel);
  }
  return result;
}

std::size_t RasterSpec::floats_per_frame() const { return channels_per_frame() * pixels_per_layer(); }
std::size_t RasterSpec::floats_per_sample() const { return raster_frame_count * floats_per_frame(); }

std::size_t layer_offset(const RasterSpec& spec, std::size_t frame, RasterChannel channel) {
  // The paper's 7 come first, then the switched-on lane layers in enum order: a layer's slot is its enum value less
  // the switched-off layers before it.
  auto slot = static_cast<std::size_t>(channel);
  if (slot >= paper_channels_per_frame) {
    if (!spec.has_channel(channel))
      throw InternalError(fmt::format("raster layer '{}' is not in this spec", to_string(channel)));
    const LaneLayers& on = spec.lane_layers;
    if (channel > RasterChannel::lane_direction_y && !on.direction) slot -= 2;
    if (channel > RasterChannel::turn_right && !on.turns) slot -= 3;
    if (channel > RasterChannel::lane_change && !on.lane_change) slot -= 1;
  }
  return frame * spec.floats_per_frame() + slot * spec.pixels_per_layer();
}

double target_heading_rad(const data::Sample& sample, const map::LaneGraph* lanes) {
  if (sample.target >= sample.agents.size() || sample.agents[sample.target].observed.empty()) return 0.0;
  const data::AgentHistory& target = sample.agents[sample.target];
  const std::optional<data::AgentState>& now = target.observed.back();
  if (!now) return 0.0;
  const double vx = now->vx_mps;
  const double vy = now->vy_mps;
  if (std::hypot(vx, vy) >= kMinHeadingSpeedMps) return std::atan2(vy, vx);
  const auto first = std::find_if(target.observed.begin(), target.observed.end(),
                                  [](const std::optional<data::AgentState>& s) { return s.has_value(); });
  const double dx = static_cast<double>(now->x_m) - (*first)->x_m;
  const double dy = static_cast<double>(now->y_m) - (*first)->y_m;
  if (std::hypot(dx, dy) >= kMinHeadingDisplacementM) return std::atan2(dy, dx);
  if (lanes == nullptr) return 0.0;
  thread_local std::vector<map::LaneIndex> nearby;  // reused: no allocation per sample
  const geometry::Point position(sample.origin_x_m + now->x_m, sample.origin_y_m + now->y_m);
  lanes->lanes_within(position, kHeadingLaneRadiusM, nearby);
  std::optional<geometry::Projection> nearest;  // ties: the lower lane index (nearby is ascending)
  for (const map::LaneIndex id : nearby) {
    const geometry::Projection p = lanes->project(id, position);
    if (!nearest || p.distance_m < nearest->distance_m) nearest = p;
  }
  return nearest ? nearest->heading_rad : 0.0;
}

Rasterizer::Rasterizer(RasterSpec spec) : spec_(spec) { spec_.validate(); }

void Rasterizer::render(const data::Sample& sample, const map::LaneGraph* lanes, double rotation_rad,
                        std::span<float> out, std::span<const LaneSignal> signals) const {
  if (out.size() != spec_.floats_per_sample())
    throw ConfigError(
        fmt::format("raster buffer has {} floats, a sample needs {}", out.size(), spec_.floats_per_sample()));
  if (!std::isfinite(rotation_rad))
    throw ConfigError(fmt::format("raster rotation must be finite (got {})", rotation_rad));
  check_sample(sample);
  for (const LaneSignal& signal : signals)
    if (signal.step >= raster_observed_steps || lanes == nullptr || signal.lane.value() >= lanes->size())
      throw InputError(
          fmt::format("sample {}: a signal state names step {} and lane {}, which the sample or its map "
                      "does not have",
                      data::sample_id(sample), signal.step, signal.lane.value()));
  std::fill(out.begin(), out.end(), 0.0F);

  const int resolution = spec_.resolution_px;
  const double size_px = resolution;
  const map::LaneGraph* map_for_heading = spec_.groups.map ? lanes : nullptr;
  const double angle = std::numbers::pi / 2 - target_heading_rad(sample, map_for_heading) + rotation_rad;
  const double pixels_per_metre = resolution / spec_.extent_m;
  const PixelTransform transform{std::cos(angle), std::sin(angle), pixels_per_metre, size_px / 2,
                                 size_px / 2 + spec_.forward_offset_m * pixels_per_metre};
  const std::size_t side = static_cast<std::size_t>(resolution);

  if (spec_.groups.map && lanes != nullptr) {
    const LaneLayers& extra = spec_.lane_layers;
    thread_local std::vector<map::LaneIndex> lane_ids;  // reused: no allocation per sample
    const double half_diagonal_m = spec_.extent_m / 2 * std::numbers::sqrt2 + spec_.metres_per_pixel() +
                                   (extra.lane_change ? kBoundaryMarginM : 0.0);
    // The square's centre in the map frame: forward_offset_m along the raster's "ahead".
    const geometry::Point centre(sample.origin_x_m + transform.sin_a * spec_.forward_offset_m,
                                 sample.origin_y_m + transform.cos_a * spec_.forward_offset_m);
    lanes->lanes_within(centre, half_diagonal_m, lane_ids);
    float* layer = out.data() + layer_offset(spec_, 0, RasterChannel::lanes);
    for (const map::LaneIndex id : lane_ids) {
      const std::vector<geometry::Point>& line = lanes->lane(id).centerline;
      double u_prev = 0;
      double w_prev = 0;
      for (std::size_t k = 0; k < line.size(); ++k) {
        const double x = line[k].x() - sample.origin_x_m;
        const double y = line[k].y() - sample.origin_y_m;
        const double u = transform.column(x, y);
        const double w = transform.row(x, y);
        if (k > 0) {
          double u0 = u_prev;
          double w0 = w_prev;
          double u1 = u;
          double w1 = w;
          if (clip_to_square(u0, w0, u1, w1, size_px)) draw_segment(layer, resolution, u0, w0, u1, w1);
        }
        u_prev = u;
        w_prev = w;
      }
    }
    const geometry::Point origin(sample.origin_x_m, sample.origin_y_m);
    const auto frame0 = [&](RasterChannel channel) { return out.data() + layer_offset(spec_, 0, channel); };
    if (extra.direction)
      for (const map::LaneIndex id : lane_ids)
        draw_direction(frame0(RasterChannel::lane_direction_x), frame0(RasterChannel::lane_direction_y), resolution,
                       transform, lanes->lane(id), origin);
    if (extra.turns)
      for (const map::LaneIndex id : lane_ids) {
        const map::Lane& lane = lanes->lane(id);
        const Movements movements = movements_of(*lanes, lane);
        if (movements.left)
          draw_centerline(frame0(RasterChannel::turn_left), resolution, transform, lane, origin, 1.0F);
        if (movements.straight)
          draw_centerline(frame0(RasterChannel::turn_straight), resolution, transform, lane, origin, 1.0F);
        if (movements.right)
          draw_centerline(frame0(RasterChannel::turn_right), resolution, transform, lane, origin, 1.0F);
      }
    if (extra.lane_change)
      for (const map::LaneIndex id : lane_ids) {
        const map::Lane& lane = lanes->lane(id);
        if (lane.left_neighbour)
          draw_side_boundary(frame0(RasterChannel::lane_change), resolution, transform, lane, origin, +1.0);
        if (lane.right_neighbour)
          draw_side_boundary(frame0(RasterChannel::lane_change), resolution, transform, lane, origin, -1.0);
      }
    if (extra.traffic_lights)
      for (std::size_t frame = 0; frame < raster_frame_count; ++frame)
        for (const LaneSignal& signal : signals)
          if (signal.step == raster_frame_steps[frame])
            draw_centerline(out.data() + layer_offset(spec_, frame, RasterChannel::traffic_light), resolution,
                            transform, lanes->lane(signal.lane), origin,
                            signal.state == SignalState::stop ? 1.0F : -1.0F);
    // The map layers other than the traffic light are the same in every frame: frame 0's, copied.
    const auto copy_to_all_frames = [&](RasterChannel channel) {
      const float* first = frame0(channel);
      for (std::size_t frame = 1; frame < raster_frame_count; ++frame)
        std::copy_n(first, spec_.pixels_per_layer(), out.data() + layer_offset(spec_, frame, channel));
    };
    copy_to_all_frames(RasterChannel::lanes);
    if (extra.direction) {
      copy_to_all_frames(RasterChannel::lane_direction_x);
      copy_to_all_frames(RasterChannel::lane_direction_y);
    }
    if (extra.turns) {
      copy_to_all_frames(RasterChannel::turn_left);
      copy_to_all_frames(RasterChannel::turn_straight);
      copy_to_all_frames(RasterChannel::turn_right);
    }
    if (extra.lane_change) copy_to_all_frames(RasterChannel::lane_change);
  }

  // The agent layers are among the paper's 7, whose slot in a frame is their enum value.
  const std::size_t frame_floats = spec_.floats_per_frame();
  const std::size_t layer_floats = spec_.pixels_per_layer();
  const auto offset = [&](std::size_t frame, RasterChannel channel) {
    return frame * frame_floats + static_cast<std::size_t>(channel) * layer_floats;
  };
  const double inverse_scale = 1.0 / spec_.velocity_scale_mps;
  for (std::size_t a = 0; a < sample.agents.size(); ++a) {
    const bool is_target = a == sample.target;
    if (is_target ? !spec_.groups.target : !spec_.groups.social) continue;
    const RasterChannel indicator = is_target ? RasterChannel::target : RasterChannel::others;
    const RasterChannel vx_layer = is_target ? RasterChannel::target_vx : RasterChannel::others_vx;
    const RasterChannel vy_layer = is_target ? RasterChannel::target_vy : RasterChannel::others_vy;
    const std::vector<std::optional<data::AgentState>>& observed = sample.agents[a].observed;
    for (std::size_t frame = 0; frame < raster_frame_count; ++frame) {
      const std::optional<data::AgentState>& state = observed[raster_frame_steps[frame]];
      if (!state) continue;
      const double u = transform.column(state->x_m, state->y_m);
      const double w = transform.row(state->x_m, state->y_m);
      if (!(u >= 0 && u < size_px && w >= 0 && w < size_px)) continue;  // outside the square (or not finite)
      const std::size_t pixel = static_cast<std::size_t>(w) * side + static_cast<std::size_t>(u);
      out[offset(frame, indicator) + pixel] = 1.0F;
      out[offset(frame, vx_layer) + pixel] =
          static_cast<float>(transform.rotated_x(state->vx_mps, state->vy_mps) * inverse_scale);
      out[offset(frame, vy_layer) + pixel] =
          static_cast<float>(transform.rotated_y(state->vx_mps, state->vy_mps) * inverse_scale);
    }
  }
}

struct MapCache::Entry {
  std::once_flag once;
  std::shared_ptr<const map::LaneGraph> graph;
  std::exception_ptr error;  // the read's failure, thrown again on every get of the key
  std::once_flag signals_once;
  std::shared_ptr<const MapSignals> signals;
  std::exception_ptr signals_error;
};

MapCache::MapCache(const data::DatasetReader& dataset) : dataset_(dataset) {}

std::shared_ptr<MapCache::Entry> MapCache::entry(const std::string& key) {
  const std::lock_guard lock(mutex_);
  std::shared_ptr<Entry>& slot = entries_[key];
  if (!slot) slot = std::make_shared<Entry>();
  return slot;
}

std::shared_ptr<const map::LaneGraph> MapCache::get(const std::string& key) {
  const std::shared_ptr<Entry> entry = this->entry(key);
  // Read outside the cache's lock: threads needing other maps do not wait for this one.
  std::call_once(entry->once, [&] {
    try {
      entry->graph = std::make_shared<const map::LaneGraph>(map::read_map(dataset_.map_path(key)).graph);
    } catch (...) {
      entry->error = std::current_exception();
    }
  });
  if (entry->error) std::rethrow_exception(entry->error);
  return entry->graph;
}

std::shared_ptr<const MapSignals> MapCache::signals(const std::string& key) {
  if (!dataset_.has_signals()) return nullptr;
  const std::shared_ptr<const map::LaneGraph> graph = get(key);
  const std::shared_ptr<Entry> entry = this->entry(key);
  std::call_once(entry->signals_once, [&] {
    try {
      if (const std::optional<data::SignalRecord> record = dataset_.signals(key))
        entry->signals = std::make_shared<const MapSignals>(resolve_signals(*record, *graph));
    } catch (...) {
      entry->signals_error = std::current_exception();
    }
  });
  if (entry->signals_error) std::rethrow_exception(entry->signals_error);
  return entry->signals;
}

MapSignals resolve_signals(const data::SignalRecord& record, const map::LaneGraph& graph) {
  MapSignals out{data::SignalTimeline(record), {}};
  for (const std::string& id : out.timeline.lane_ids()) out.lanes.push_back(graph.find(id));
  return out;
}

void sample_signals(const data::Sample& sample, const MapSignals& signals, double step_s,
                    std::vector<LaneSignal>& out) {
  out.clear();
  for (std::size_t step = 0; step < raster_observed_steps; ++step) {
    const double t_s = sample.t0_s - static_cast<double>(raster_observed_steps - 1 - step) * step_s;
    const std::uint64_t sim_step = signals.timeline.step_at(t_s);
    for (std::size_t k = 0; k < signals.lanes.size(); ++k) {
      if (!signals.lanes[k]) continue;
      const std::optional<char> letter = signals.timeline.letter_at(k, sim_step);
      if (!letter) continue;
      if (const std::optional<SignalState> state = data::signal_state_of(*letter))
        out.push_back({step, *signals.lanes[k], *state});
    }
  }
}

std::string missing_signals_note(const data::DatasetReader& dataset, const RasterSpec& spec) {
  if (!spec.lane_layers.traffic_lights || !spec.groups.map || dataset.has_signals()) return "";
  return fmt::format(
      "dataset {} records no traffic-light states (not a SUMO build, or one from before they were recorded): "
      "the traffic light layer stays zeros (unknown)",
      dataset.root().string());
}

void draw_sample(const Rasterizer& rasterizer, MapCache& maps, const data::Sample& sample, double rotation_rad,
                 std::span<float> out, SampleDrawState& state) {
  if (state.map_key != sample.map_key) {
    const RasterSpec& spec = rasterizer.spec();
    state.map = maps.get(sample.map_key);
    state.signals = spec.lane_layers.traffic_lights && spec.groups.map ? maps.signals(sample.map_key) : nullptr;
    state.map_key = sample.map_key;
  }
  state.sample_signals.clear();
  if (state.signals)
    sample_signals(sample, *state.signals, maps.dataset().manifest().build.window.step_s, state.sample_signals);
  rasterizer.render(sample, state.map.get(), rotation_rad, out, state.sample_signals);
}

}  // namespace actseq::predictor
