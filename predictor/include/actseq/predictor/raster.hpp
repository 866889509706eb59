// The network's input (the paper's "Input and Output Representation"): a sample drawn on the fly as 5 frames x
// 7 float layers of lane centerlines, target and other agents (plus the optional lane layers of issue #20), and the
// cache of the lane graphs samples refer to.
//
// Conventions (what a layer holds, so the network, `actseq raster` and the tests agree):
// - Raster frame: centred on the sample's origin (the target's smoothed position at t0), rotated so that the
//   target's heading at t0 points up, then rotated counter-clockwise by `rotation_rad` (the augmentation: the
//   whole scene turns, the target stays at its pixel). x grows to the right (columns), y grows ahead (towards
//   row 0). The square spans extent_m; pixel (row r, col c) covers x in [c, c + 1) * px - extent / 2 and
//   y in (extent / 2 + f - (r + 1) * px, extent / 2 + f - r * px], f = forward_offset_m, so the origin is the
//   top-left corner of pixel (res / 2 + f / px, res / 2). f = 0 (the paper): the target in the centre, 25 m seen
//   ahead at 50 m; f = 15: 40 m ahead, 10 m behind.
// - The target's heading at t0: the direction of its smoothed velocity at t0; below 0.5 m/s (a standing car's
//   velocity direction is noise) the direction of its observed displacement (step 0 -> t0) if that is at least
//   0.5 m; else (7 % of the SUMO step-6 training samples: cars waiting at junctions) the direction of the nearest
//   lane centerline within 5 m of the target, when there is a map and the map group is on (an ablation without
//   the map must not see it through the orientation either); else 0 rad (the map frame's +x points up).
// - Indicator layers (target, others): 1 in the one pixel containing the agent (the paper's one-hot layer).
// - Velocity layers: the agent's velocity rotated into the raster frame like its position, divided by
//   velocity_scale_mps, in the same pixel (0 elsewhere): a car driving straight ahead at 10 m/s reads
//   target_vy = +1 with the default scale. The paper says "global coordinates"; in a rotated raster, velocities
//   in the raster frame are the ones that stay consistent with the drawn positions under the augmentation.
//   Several other agents in one pixel: the later one in the sample's agent order wins.
// - Agents outside the square and agents absent at a frame's step are not drawn in that frame.
// - Lane layer: centerlines of the lanes within the square (LaneGraph::lanes_within around the square's centre in
//   the map frame), 1 px wide, walked in sub-pixel steps (value 1), clipped to the square; the same in all 5 frames.
// - Optional lane layers (LaneLayers, all off in the paper's spec), after the paper's 7 in this order, each the same
//   in all 5 frames unless said otherwise; lanes drawn in ascending index, a later lane wins a shared pixel:
//   - lane direction x, lane direction y (`direction`): on the centerline pixels, the unit vector of the lane's
//     driving direction in the raster frame (x right, y ahead): a lane the target drives along reads (0, +1), the
//     opposite lane (0, -1); signed, 0 off the lanes.
//   - turn left, turn straight, turn right (`turns`): 1 on the centerline of a lane that makes or leads to that
//     movement. A junction lane (in_intersection, or a turn other than none) makes its own TurnDirection (none:
//     straight; a U-turn counts as left); a lane before a junction leads to the movements of its junction
//     successors (a lane whose only successors turn left is a left-turn lane; a shared left/straight lane lights
//     both). Lanes without a junction successor (a plain road) are in none of the three.
//   - lane change (`lane_change`): 1 on the boundary between a lane and each of its left/right neighbours (same
//     direction, where the lane graph allows a lane change): the lane's centerline shifted by half its width
//     towards the neighbour, segment by segment.
//   - traffic light (`traffic_lights`): per frame, on the centerline of each lane with a signal state at that
//     frame's step: +1 stop (red, amber, red-amber), -1 go (green); 0 where no state is known. States come from the
//     caller (LaneSignal): SUMO datasets record them per junction lane of each signalled link (data/signals.hpp,
//     sample_signals below), so a car waiting at a red light sees +1 on the junction lanes just ahead of it;
//     datasets without records (Argoverse, SUMO datasets built before them) give none and the layer is all zeros,
//     which reads "no signal state known", never "green".
// - A switched-off input group (InputGroups) renders as zeros, so the network's input shape never changes; the
//   lane layers belong to the map group.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/data/sample.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::predictor {

// Observed steps drawn (t = -1.9, -1.5, -1.0, -0.5, 0 s); the last is t0.
inline constexpr std::array<std::size_t, 5> raster_frame_steps = {0, 4, 9, 14, 19};
inline constexpr std::size_t raster_frame_count = 5;
// The number of observed steps a sample must have for these frames (the last frame is t0).
inline constexpr std::size_t raster_observed_steps = 20;
// The paper's O_t = (m, 1_target, v_target, 1_other, v_other): 5 parts, 7 layers (velocities have x and y). A spec
// with lane layers has more per frame: RasterSpec::channels_per_frame().
inline constexpr std::size_t paper_channels_per_frame = 7;
// Every layer a frame can hold, in buffer order (a spec holds the paper's 7 and the lane layers it switches on).
enum class RasterChannel : std::uint8_t {
  lanes,
  target,
  target_vx,
  target_vy,
  others,
  others_vx,
  others_vy,
  lane_direction_x,
  lane_direction_y,
  turn_left,
  turn_straight,
  turn_right,
  lane_change,
  traffic_light,
};
inline constexpr std::array<RasterChannel, paper_channels_per_frame> paper_raster_channels = {
    RasterChannel::lanes,  RasterChannel::target,    RasterChannel::target_vx, RasterChannel::target_vy,
    RasterChannel::others, RasterChannel::others_vx, RasterChannel::others_vy};
// "lanes", "target", "target vx", ..., "lane direction x", "turn left", "lane change", "traffic light"
std::string_view to_string(RasterChannel channel);
// True for the layers with signed values: the four velocities, the lane direction and the traffic light.
constexpr bool is_signed(RasterChannel channel) {
  return channel == RasterChannel::target_vx || channel == RasterChannel::target_vy ||
         channel == RasterChannel::others_vx || channel == RasterChannel::others_vy ||
         channel == RasterChannel::lane_direction_x || channel == RasterChannel::lane_direction_y ||
         channel == RasterChannel::traffic_light;
}

// Input groups of the ablation (step 8): a group switched off renders as zeros.
struct InputGroups {
  bool target = true;  // target, target_vx, target_vy
  bool social = true;  // others, others_vx, others_vy
  bool map = true;     // lanes
  bool operator==(const InputGroups&) const = default;
};

// Lane layers beyond the paper's (issue #20 part 3), each one ablation switch; all off: the paper's input.
struct LaneLayers {
  bool direction = false;       // lane direction x, lane direction y
  bool turns = false;           // turn left, turn straight, turn right
  bool lane_change = false;     // lane change
  bool traffic_lights = false;  // traffic light
  bool operator==(const LaneLayers&) const = default;
};

struct RasterSpec {
  int resolution_px = 128;  // the paper: 128 x 128
  double extent_m = 50.0;   // the paper: 50 x 50 m
  InputGroups groups;
  double velocity_scale_mps = 10.0;  // velocity layers hold v / scale
  // The square's centre lies this far ahead of the target (in its frame): 0 the paper's centred crop.
  double forward_offset_m = 0.0;
  LaneLayers lane_layers;

  // ConfigError naming the field: resolution_px in 8..512, extent_m and velocity_scale_mps finite and > 0,
  // forward_offset_m finite in [0, extent_m / 2) (the target stays inside the square).
  void validate() const;
  std::size_t pixels_per_layer() const;
  std::size_t channels_per_frame() const;       // 7 + the lane layers switched on
  std::vector<RasterChannel> channels() const;  // a frame's layers in buffer order
  bool has_channel(RasterChannel channel) const;
  std::size_t floats_per_frame() const;   // channels_per_frame * res * res
  std::size_t floats_per_sample() const;  // 5 * channels_per_frame * res * res
  double metres_per_pixel() const { return extent_m / resolution_px; }
};

// Offset of layer (frame, channel) in a sample's buffer, in floats. InternalError for a channel the spec does not
// hold.
std::size_t layer_offset(const RasterSpec& spec, std::size_t frame, RasterChannel channel);

// A traffic signal's state for the traffic-light layer: stop = red or amber, go = green (data/signals.hpp).
using SignalState = data::SignalState;
// One lane's signal state at one observed step (0..19) of a sample (a source that records signals gives these).
struct LaneSignal {
  std::size_t step = 0;
  map::LaneIndex lane;
  SignalState state = SignalState::stop;
};

// The target's heading at t0 in the map frame (radians from +x, counter-clockwise), by the rule above; `lanes`
// null: no lane fallback.
double target_heading_rad(const data::Sample& sample, const map::LaneGraph* lanes = nullptr);

class Rasterizer {
 public:
  explicit Rasterizer(RasterSpec spec);  // validates
  const RasterSpec& spec() const { return spec_; }

  // Writes the sample's 5 x channels_per_frame layers into `out` (all of it: no need to clear it first).
  // out.size() must be floats_per_sample(); layout [frame][channel][row][col]; indicators and lanes 0/1,
  // velocities signed. `lanes` may be null (no map: lane layers zero). `signals`: the signal states the traffic
  // light layer draws (lanes of `lanes`; none known: empty). Throws ConfigError for a wrong buffer size or a
  // non-finite rotation, InputError naming the sample when it does not have 20 observed steps per agent or its
  // target index is out of range, or a signal names a step or lane that does not exist. Allocates nothing once a
  // thread has rendered its first sample.
  void render(const data::Sample& sample, const map::LaneGraph* lanes, double rotation_rad, std::span<float> out,
              std::span<const LaneSignal> signals = {}) const;

 private:
  RasterSpec spec_;
};

// A map's traffic-light states with their lanes resolved in the map's lane graph: timeline lane k is lanes[k] of the
// graph, nullopt for a lane the graph does not have (a SUMO junction lane the reader left out).
struct MapSignals {
  data::SignalTimeline timeline;
  std::vector<std::optional<map::LaneIndex>> lanes;  // parallel to timeline.lane_ids()
};
MapSignals resolve_signals(const data::SignalRecord& record, const map::LaneGraph& graph);

// The signal states of a sample's observed steps 0..19 (step i at time t0 - (19 - i) * step_s), in (step, lane)
// order, into `out` (cleared first; reuse it: no allocation once it has grown). A lane whose signal is off or not yet
// recorded at a step has no entry there.
void sample_signals(const data::Sample& sample, const MapSignals& signals, double step_s, std::vector<LaneSignal>& out);

// The line a command prints once when `spec` draws traffic lights from `dataset` but the dataset records no signal
// states (the layer stays zeros, "unknown"); empty otherwise.
std::string missing_signals_note(const data::DatasetReader& dataset, const RasterSpec& spec);

// The lane graphs of one dataset (Sample::map_key -> DatasetReader::map_path -> map::read_map), each read once and
// shared between threads, and their traffic-light states. Thread-safe; a map that fails to read throws its error on
// every get() of its key. The cache keeps a reference to `dataset`, which must outlive it.
class MapCache {
 public:
  explicit MapCache(const data::DatasetReader& dataset);
  std::shared_ptr<const map::LaneGraph> get(const std::string& key);
  // The map's signal states resolved in get(key)'s graph, read once; nullptr when the dataset has no record for it.
  std::shared_ptr<const MapSignals> signals(const std::string& key);
  const data::DatasetReader& dataset() const { return dataset_; }

 private:
  struct Entry;
  std::shared_ptr<Entry> entry(const std::string& key);
  const data::DatasetReader& dataset_;
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Entry>, std::less<>> entries_;
};

// What draw_sample keeps between calls of one thread: the last sample's map (consecutive samples mostly share one,
// so the cache's lock is skipped) and the signal buffer (no allocation once grown). One per thread.
struct SampleDrawState {
  std::optional<std::string> map_key;
  std::shared_ptr<const map::LaneGraph> map;
  std::shared_ptr<const MapSignals> signals;  // of map_key; null: none recorded (or the spec draws none)
  std::vector<LaneSignal> sample_signals;     // the last sample's, as drawn
};

// One sample's raster exactly as training (BatchLoader), `actseq raster` and the Python Dataset draw it: its lane
// graph from `maps`, the signal states it observed when the spec draws traffic lights and the dataset records them
// (sample_signals), then Rasterizer::render. Throws what those throw.
void draw_sample(const Rasterizer& rasterizer, MapCache& maps, const data::Sample& sample, double rotation_rad,
                 std::span<float> out, SampleDrawState& state);

}  // namespace actseq::predictor
