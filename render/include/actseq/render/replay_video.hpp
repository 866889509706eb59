// Video of a closed-loop replay: lanes, vehicles coloured by their predicted action (ringed in the true one), the
// ego's neighbours' probability bars; an MP4 through OpenCV, or numbered PNG frames when no MP4 codec is present.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/map/geometry.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/render/canvas.hpp"

namespace actseq::render {

// One vehicle at one frame, as the replay loop knows it.
struct ReplayVehicle {
  std::string id;
  geometry::Point centre;  // map metres
  double heading_rad = 0;  // math convention: from +x, counter-clockwise
  double length_m = 4.5;
  double width_m = 1.8;
  // First non-cruise action of the most likely predicted ordered sequence (cruise if none); nullopt: no prediction
  // yet (drawn grey).
  std::optional<data::Action> predicted;
  // The same for the realised truth over the same 3 s; nullopt: unknown (no ring).
  std::optional<data::Action> truth;
  std::string predicted_sequence;  // e.g. "c,ll" (shown in the neighbour panel)
  std::string true_sequence;
  // Per class in data::all_actions order (c, tl, tr, ll, lr): the max over the 30 future steps of the last prediction.
  std::array<double, data::action_count> class_probability{};
  bool is_ego = false;
  bool is_neighbour = false;  // one of the ego's neighbours: a row of probability bars in the panel
};

struct ReplayFrame {
  double time_s = 0;
  std::vector<ReplayVehicle> vehicles;
};

// A fixed part of the map (e.g. the whole network): the box is fitted into the map area, keeping its aspect.
struct FixedView {
  geometry::BoundingBox box;
};
// The map area follows the ego, `radius_m` from its centre to the nearer edge of the map area. A frame without an
// ego keeps the last centre (the graph's centre before the first ego).
struct FollowEgoView {
  double radius_m = 50.0;
};
using ReplayView = std::variant<FixedView, FollowEgoView>;

// What the video writer reports as it goes: `done` frames of `total` (0 when the caller did not say).
using VideoProgress = std::function<void(std::size_t done, std::size_t total)>;

struct ReplayVideoOptions {
  ReplayView view = FollowEgoView{};
  double frames_per_second = 10.0;
  PixelSize frame_size{1280, 720};  // map area on the left, neighbour panel (panel_width_px) on the right; even sides
  int panel_width_px = 400;
  std::size_t max_neighbour_rows = 8;  // nearest to the ego first
  std::string title;                   // first line of the panel, e.g. the scenario; may be empty
  // Where PNG frames go when no MP4 codec opens: frame_000001.png, ... Empty: "frames" beside the video path.
  std::filesystem::path frames_dir;
  bool force_png_frames = false;    // skip the codec check (tests, or a player without MP4 support)
  std::size_t expected_frames = 0;  // the `total` passed to progress (0: unknown)
  VideoProgress progress;           // after every frame; may be empty
  // The one line said when falling back to PNG frames; empty: printed on stderr.
  std::function<void(const std::string& line)> notice;

  void validate() const;  // ConfigError naming the bad field
};

// What finish() wrote.
struct ReplayVideoResult {
  std::filesystem::path path;  // the MP4, or the frames folder
  std::size_t frame_count = 0;
  std::string codec;  // "mp4v", "avc1", or "png"
};

// Writes frames as they come. Construction checks the output and opens the codec (tries "mp4v", then "avc1"; none:
// PNG frames, said in one line). Everything goes to a temporary beside the output; finish() renames it into place,
// so a killed run leaves no half video. The lanes are drawn once and kept as the background.
// IoError when the output exists as something other than a regular file (the frames folder: other than a folder).
// `graph` must outlive the writer.
class ReplayVideoWriter {
 public:
  ReplayVideoWriter(std::filesystem::path video_path, const map::LaneGraph& graph, ReplayVideoOptions options);
  ReplayVideoWriter(const ReplayVideoWriter&) = delete;
  ReplayVideoWriter& operator=(const ReplayVideoWriter&) = delete;
  ReplayVideoWriter(ReplayVideoWriter&&) noexcept;
  ReplayVideoWriter& operator=(ReplayVideoWriter&&) noexcept;
  ~ReplayVideoWriter();  // without finish(): the temporary is removed, nothing is left behind

  const std::string& codec() const;  // decided at construction
  void add(const ReplayFrame& frame);
  // Closes and renames into place; ConfigError when no frame was added, for a second call, and for add() after it.
  ReplayVideoResult finish();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// All frames at once, with options.expected_frames set to frames.size().
ReplayVideoResult render_replay_video(const std::filesystem::path& video_path, const map::LaneGraph& graph,
                                      const std::vector<ReplayFrame>& frames, ReplayVideoOptions options = {});

// The picture of one frame, as the writer encodes it (tests, single stills).
Canvas draw_replay_frame(const map::LaneGraph& graph, const ReplayFrame& frame, const ReplayVideoOptions& options);

// "[#########-----------]  45% 270/600 frames" (total 0: "270 frames"), for a progress line on a terminal.
std::string format_progress_bar(std::size_t done, std::size_t total, std::string_view unit = "frames",
                                int bar_width = 30);

}  // namespace actseq::render
