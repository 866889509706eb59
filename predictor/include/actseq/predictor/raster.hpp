// The network's input (the paper's "Input and Output Representation"): a sample drawn on the fly as 5 frames x
// 7 float layers of lane centerlines, target and other agents, plus the cache of the lane graphs samples refer to.
//
// Conventions (what a layer holds, so the network, `actseq raster` and the tests agree):
// - Raster frame: centred on the sample's origin (the target's smoothed position at t0), rotated so that the
//   target's heading at t0 points up, then rotated counter-clockwise by `rotation_rad` (the augmentation: the
//   whole scene turns, the target stays in the centre). x grows to the right (columns), y grows ahead (towards
//   row 0). The square spans extent_m; pixel (row r, col c) covers x in [c, c + 1) * px - extent / 2 and
//   y in (extent / 2 - (r + 1) * px, extent / 2 - r * px], so the origin is the top-left corner of pixel
//   (res / 2, res / 2).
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
// - Lane layer: centerlines of the lanes within the square (LaneGraph::lanes_within around the origin in the map
//   frame), 1 px wide, walked in sub-pixel steps (value 1), clipped to the square; the same in all 5 frames.
// - A switched-off input group (InputGroups) renders as zeros, so the network's input shape never changes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>

#include "actseq/data/dataset.hpp"
#include "actseq/data/sample.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::predictor {

// Observed steps drawn (t = -1.9, -1.5, -1.0, -0.5, 0 s); the last is t0.
inline constexpr std::array<std::size_t, 5> raster_frame_steps = {0, 4, 9, 14, 19};
inline constexpr std::size_t raster_frame_count = 5;
// The number of observed steps a sample must have for these frames (the last frame is t0).
inline constexpr std::size_t raster_observed_steps = 20;
inline constexpr std::size_t raster_channels_per_frame = 7;
// The paper's O_t = (m, 1_target, v_target, 1_other, v_other): 5 parts, 7 layers (velocities have x and y).
enum class RasterChannel : std::uint8_t { lanes, target, target_vx, target_vy, others, others_vx, others_vy };
inline constexpr std::array<RasterChannel, raster_channels_per_frame> all_raster_channels = {
    RasterChannel::lanes,  RasterChannel::target,    RasterChannel::target_vx, RasterChannel::target_vy,
    RasterChannel::others, RasterChannel::others_vx, RasterChannel::others_vy};
// "lanes", "target", "target vx", ...
std::string_view to_string(RasterChannel channel);
// True for the four velocity layers (signed values).
constexpr bool is_velocity(RasterChannel channel) {
  return channel == RasterChannel::target_vx || channel == RasterChannel::target_vy ||
         channel == RasterChannel::others_vx || channel == RasterChannel::others_vy;
}

// Input groups of the ablation (step 8): a group switched off renders as zeros.
struct InputGroups {
  bool target = true;  // target, target_vx, target_vy
  bool social = true;  // others, others_vx, others_vy
  bool map = true;     // lanes
  bool operator==(const InputGroups&) const = default;
};

struct RasterSpec {
  int resolution_px = 128;  // the paper: 128 x 128
  double extent_m = 50.0;   // the paper: 50 x 50 m
  InputGroups groups;
  double velocity_scale_mps = 10.0;  // velocity layers hold v / scale

  // ConfigError naming the field: resolution_px in 8..512, extent_m and velocity_scale_mps finite and > 0.
  void validate() const;
  std::size_t pixels_per_layer() const;
  std::size_t floats_per_frame() const;   // 7 * res * res
  std::size_t floats_per_sample() const;  // 5 * 7 * res * res
  double metres_per_pixel() const { return extent_m / resolution_px; }
};

// Offset of layer (frame, channel) in a sample's buffer, in floats.
std::size_t layer_offset(const RasterSpec& spec, std::size_t frame, RasterChannel channel);

// The target's heading at t0 in the map frame (radians from +x, counter-clockwise), by the rule above; `lanes`
// null: no lane fallback.
double target_heading_rad(const data::Sample& sample, const map::LaneGraph* lanes = nullptr);

class Rasterizer {
 public:
  explicit Rasterizer(RasterSpec spec);  // validates
  const RasterSpec& spec() const { return spec_; }

  // Writes the sample's 35 layers into `out` (all of it: no need to clear it first). out.size() must be
  // floats_per_sample(); layout [frame][channel][row][col]; indicators and lanes 0/1, velocities signed.
  // `lanes` may be null (no map: lane layer zero). Throws ConfigError for a wrong buffer size or a non-finite
  // rotation, InputError naming the sample when it does not have 20 observed steps per agent or its target
  // index is out of range. Allocates nothing once a thread has rendered its first sample.
  void render(const data::Sample& sample, const map::LaneGraph* lanes, double rotation_rad, std::span<float> out) const;

 private:
  RasterSpec spec_;
};

// The lane graphs of one dataset (Sample::map_key -> DatasetReader::map_path -> map::read_map), each read once and
// shared between threads. Thread-safe; a map that fails to read throws its error on every get() of its key. The
// cache keeps a reference to `dataset`, which must outlive it.
class MapCache {
 public:
  explicit MapCache(const data::DatasetReader& dataset);
  std::shared_ptr<const map::LaneGraph> get(const std::string& key);

 private:
  struct Entry;
  const data::DatasetReader& dataset_;
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Entry>, std::less<>> entries_;
};

}  // namespace actseq::predictor
