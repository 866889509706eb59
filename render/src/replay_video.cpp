#include "actseq/render/replay_video.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>
#include <utility>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/staged_outputs.hpp"
#include "actseq/render/action_colours.hpp"
#include "actseq/render/draw.hpp"
#include "actseq/render/lane_graph_drawing.hpp"
#include "opencv_view.hpp"
#include "png_opencv.hpp"

namespace actseq::render {

namespace fs = std::filesystem;
using detail::bgr;
using detail::image_of;

void ReplayVideoOptions::validate() const {
  if (!std::isfinite(frames_per_second) || frames_per_second <= 0 || frames_per_second > 240)
    throw ConfigError(fmt::format("replay video: frames per second must be in (0, 240], got {}", frames_per_second));
  if (frame_size.width % 2 != 0 || frame_size.height % 2 != 0 || frame_size.height < 240 || frame_size.width > 7680 ||
      frame_size.height > 4320) {
    throw ConfigError(
        fmt::format("replay video: frame size must be even, at least 240 px high and at most 7680 x 4320, "
                    "got {} x {}",
                    frame_size.width, frame_size.height));
  }
  if (panel_width_px < 200 || frame_size.width - panel_width_px < 200) {
    throw ConfigError(
        fmt::format("replay video: the panel ({} px) needs at least 200 px and must leave 200 px of the "
                    "{} px frame for the map",
                    panel_width_px, frame_size.width));
  }
  if (max_neighbour_rows > 32)
    throw ConfigError(fmt::format("replay video: at most 32 neighbour rows, got {}", max_neighbour_rows));
  if (const auto* fixed = std::get_if<FixedView>(&view)) {
    if (fixed->box.empty() || !fixed->box.min.allFinite() || !fixed->box.max.allFinite())
      throw ConfigError("replay video: the fixed view needs a non-empty, finite box");
  } else if (const auto* follow = std::get_if<FollowEgoView>(&view)) {
    if (!std::isfinite(follow->radius_m) || follow->radius_m <= 0)
      throw ConfigError(fmt::format("replay video: the follow-ego radius must be > 0 m, got {}", follow->radius_m));
  }
}

namespace {

constexpr std::array<const char*, 2> kCodecs{"mp4v", "avc1"};  // in the order tried

// A canvas of exactly width x height pixels whose pixel (0, 0) shows `top_left` (world metres).
Canvas canvas_at(const geometry::Point& top_left, double pixels_per_metre, int width, int height) {
  geometry::BoundingBox box;
  box.extend(top_left);
  // Half a pixel short of the size, so at_resolution's ceil() lands on it despite rounding.
  box.extend(geometry::Point(top_left.x() + (width - 0.5) / pixels_per_metre,
                             top_left.y() - (height - 0.5) / pixels_per_metre));
  CanvasOptions options;
  options.margin_px = 0;
  options.max_side_px = std::max({options.max_side_px, width, height});
  return Canvas::at_resolution(box, pixels_per_metre, options);
}

// A muted map, so that the vehicles' action colours are the only strong colours in the picture.
LaneGraphStyle replay_lane_style(double frame_scale, double background_scale) {
  LaneGraphStyle style;
  const Colour lane_line{172, 172, 172};
  style.straight = lane_line;
  style.left_turn = lane_line;
  style.right_turn = lane_line;
  style.uturn = lane_line;
  style.intersection = palette::mid_grey;
  style.intersection_opacity = 0.25;
  style.draw_legend = false;
  style.draw_scale_bar = false;  // drawn per frame: the background is larger than a frame
  // draw_lane_graph scales strokes with the canvas (overlay_scale): the background is bigger than a frame, so its
  // pixel sizes are shrunk to look as they would drawn on the frame itself.
  const double shrink = frame_scale / background_scale;
  style.centerline_px = std::max(1, static_cast<int>(std::lround(2 * shrink)));
  style.arrow_length_px *= shrink;
  style.arrow_spacing_px *= 2 * shrink;  // half as many arrows as a map picture: the cars matter here
  return style;
}

struct RankedNeighbour {
  const ReplayVehicle* vehicle;
  double distance_m;
};

// Draws frames: the lanes come from a cached background canvas (redrawn when a follow-ego view leaves it).
class FrameRenderer {
 public:
  FrameRenderer(const map::LaneGraph& graph, ReplayVideoOptions options)
      : graph_(&graph), options_(std::move(options)) {
    options_.validate();
    map_width_px_ = options_.frame_size.width - options_.panel_width_px;
    const int height = options_.frame_size.height;
    frame_scale_ = std::clamp(std::max(options_.frame_size.width, height) / 1000.0, 1.0, 3.0);
    text_scale_ = height / 720.0;
    if (const auto* fixed = std::get_if<FixedView>(&options_.view)) {
      const geometry::Point extent = (fixed->box.max - fixed->box.min).cwiseMax(geometry::Point(1.0, 1.0));
      pixels_per_metre_ = std::min(map_width_px_ / extent.x(), height / extent.y());
      centre_ = 0.5 * (fixed->box.min + fixed->box.max);
    } else {
      pixels_per_metre_ = std::min(map_width_px_, height) / (2.0 * std::get<FollowEgoView>(options_.view).radius_m);
      const geometry::BoundingBox& bounds = graph.bounds();
      centre_ = bounds.empty() ? geometry::Point(0, 0) : geometry::Point(0.5 * (bounds.min + bounds.max));
    }
  }

  Canvas draw(const ReplayFrame& frame) {
    for (const ReplayVehicle& v : frame.vehicles) {
      if (!v.centre.allFinite() || !std::isfinite(v.heading_rad) || !(v.length_m > 0) || !(v.width_m > 0) ||
          !std::isfinite(v.length_m) || !std::isfinite(v.width_m)) {
        throw GeometryError(
            fmt::format("replay frame at t = {:.2f} s: vehicle {} has a non-finite position or "
                        "heading, or a non-positive size",
                        frame.time_s, v.id));
      }
    }
    const ReplayVehicle* ego = nullptr;
    for (const ReplayVehicle& v : frame.vehicles)
      if (v.is_ego) ego = &v;
    if (ego != nullptr && std::holds_alternative<FollowEgoView>(options_.view)) centre_ = ego->centre;

    Canvas canvas = framed_background();
    const std::vector<RankedNeighbour> neighbours = ranked_neighbours(frame, ego);
    for (const ReplayVehicle& v : frame.vehicles)
      if (!v.is_ego) draw_vehicle(canvas, v);
    if (ego != nullptr) draw_vehicle(canvas, *ego);  // on top of anything it overlaps
    for (std::size_t row = 0; row < neighbours.size(); ++row) label_vehicle(canvas, *neighbours[row].vehicle, row + 1);
    draw_scale_bar(canvas, Corner::bottom_left);
    draw_panel(canvas, frame, ego, neighbours);
    return canvas;
  }

 private:
  // The frame's canvas with the lanes copied in from the background, its top-left snapped to the background's
  // pixel grid (the view centre moves by whole pixels, so the copy needs no resampling).
  Canvas framed_background() {
    const int width = options_.frame_size.width;
    const int height = options_.frame_size.height;
    const geometry::Point wanted_top_left =
        centre_ + geometry::Point(-0.5 * map_width_px_ / pixels_per_metre_, 0.5 * height / pixels_per_metre_);
    if (!background_ || !covers(*background_, wanted_top_left)) draw_background(wanted_top_left);
    const geometry::Point origin = background_->to_world({0.0, 0.0});
    const int column = static_cast<int>(std::lround((wanted_top_left.x() - origin.x()) * pixels_per_metre_));
    const int row = static_cast<int>(std::lround((origin.y() - wanted_top_left.y()) * pixels_per_metre_));
    Canvas canvas = canvas_at(background_->to_world({static_cast<double>(column), static_cast<double>(row)}),
                              pixels_per_metre_, width, height);
    image_of (*background_)(cv::Rect(column, row, width, height)).copyTo(image_of(canvas));
    return canvas;
  }

  bool covers(const Canvas& background, const geometry::Point& top_left) const {
    const PixelPoint p = background.to_pixel(top_left);
    const double column = std::round(p.x);
    const double row = std::round(p.y);
    return column >= 0 && row >= 0 && column + options_.frame_size.width <= background.width_px() &&
           row + options_.frame_size.height <= background.height_px();
  }

  // A follow-ego background reaches one map area beyond the frame on every side, so it is redrawn only after the
  // ego has travelled about a map area; a fixed view's background is the frame itself.
  void draw_background(const geometry::Point& frame_top_left) {
    const bool follow = std::holds_alternative<FollowEgoView>(options_.view);
    const int extra_columns = follow ? map_width_px_ : 0;
    const int extra_rows = follow ? options_.frame_size.height : 0;
    const geometry::Point top_left =
        frame_top_left + geometry::Point(-extra_columns / pixels_per_metre_, extra_rows / pixels_per_metre_);
    Canvas background = canvas_at(top_left, pixels_per_metre_, options_.frame_size.width + 2 * extra_columns,
                                  options_.frame_size.height + 2 * extra_rows);
    draw_lane_graph(background, *graph_, replay_lane_style(frame_scale_, overlay_scale(background)));
    background_ = std::move(background);
  }

  std::vector<RankedNeighbour> ranked_neighbours(const ReplayFrame& frame, const ReplayVehicle* ego) const {
    std::vector<RankedNeighbour> ranked;
    for (const ReplayVehicle& v : frame.vehicles)
      if (v.is_neighbour && !v.is_ego) ranked.push_back({&v, ego != nullptr ? (v.centre - ego->centre).norm() : 0.0});
    std::sort(ranked.begin(), ranked.end(), [](const RankedNeighbour& a, const RankedNeighbour& b) {
      if (a.distance_m != b.distance_m) return a.distance_m < b.distance_m;
      return a.vehicle->id < b.vehicle->id;
    });
    if (ranked.size() > options_.max_neighbour_rows) ranked.resize(options_.max_neighbour_rows);
    return ranked;
  }

  // Width of the ring in the true action's colour around a vehicle: visible at any zoom.
  double ring_m() const { return std::max(0.5, 3.5 / pixels_per_metre_); }

  // An oriented box filled with the predicted action's colour, ringed in the true action's colour.
  void draw_vehicle(Canvas& canvas, const ReplayVehicle& v) const {
    const geometry::Point forward(std::cos(v.heading_rad), std::sin(v.heading_rad));
    // At least a few pixels, so a car stays visible on a zoomed-out network view.
    const double length_m = std::max(v.length_m, 6.0 / pixels_per_metre_);
    const double width_m = std::max(v.width_m, 3.0 / pixels_per_metre_);
    const double ring = ring_m();
    const auto band = [&](double half_length_m) {
      return std::array<geometry::Point, 2>{v.centre - forward * half_length_m, v.centre + forward * half_length_m};
    };
    if (v.is_ego) {
      const double outer = ring + 2.5 / pixels_per_metre_;
      draw_band(canvas, band(0.5 * length_m + outer), palette::black, width_m + 2 * outer);
    }
    if (v.truth) draw_band(canvas, band(0.5 * length_m + ring), action_colour(v.truth), width_m + 2 * ring);
    draw_band(canvas, band(0.5 * length_m), action_colour(v.predicted), width_m);
    // The front: a dark nose triangle in the front quarter (the middle keeps the predicted colour).
    const double nose_px = std::min(0.3 * length_m, 0.8 * width_m) * pixels_per_metre_;
    if (nose_px >= 3.0)
      draw_arrow_head(canvas, v.centre + forward * (0.5 * length_m - 0.05 * length_m), v.heading_rad,
                      palette::dark_grey, nose_px);
  }

  // The neighbour's row number (as in the panel), or "ego", beside the vehicle.
  void label_vehicle(Canvas& canvas, const ReplayVehicle& v, std::size_t row) const {
    const PixelPoint at = canvas.to_pixel(v.centre);
    const double reach_px = (0.5 * std::max(v.length_m, v.width_m) + ring_m()) * pixels_per_metre_;
    TextStyle style;
    style.colour = palette::black;
    style.height_px = 12.0 * text_scale_;
    draw_text_px(canvas, {at.x + 0.75 * reach_px + 2, at.y - 0.75 * reach_px - 2}, fmt::format("{}", row), style);
  }

  void draw_panel(Canvas& canvas, const ReplayFrame& frame, const ReplayVehicle* ego,
                  const std::vector<RankedNeighbour>& neighbours) const {
    cv::Mat image = image_of(canvas);
    const int height = options_.frame_size.height;
    const int left = map_width_px_;
    const double k = text_scale_;
    const auto px = [k](double size) { return static_cast<int>(std::lround(size * k)); };
    cv::rectangle(image, cv::Rect(left, 0, options_.panel_width_px, height), bgr(palette::white), cv::FILLED);
    cv::line(image, {left, 0}, {left, height}, bgr(palette::mid_grey), 1);
    const int x = left + px(16);
    const int right = options_.frame_size.width - px(16);
    double y = px(10);

    TextStyle text;
    text.halo = false;
    text.height_px = 12.0 * k;
    TextStyle heading = text;
    heading.colour = palette::black;
    const auto line = [&](const std::string& s, const TextStyle& style, double gap = 8.0) {
      y += style.height_px;
      draw_text_px(canvas, {static_cast<double>(x), y}, s, style);
      y += gap * k;
    };
    if (!options_.title.empty()) line(options_.title, text);
    TextStyle big = heading;
    big.height_px = 20.0 * k;
    line(fmt::format("t = {:.1f} s", frame.time_s), big, 10.0);
    line(ego != nullptr ? fmt::format("ego: {} (black outline)", ego->id) : std::string("no ego in this frame"), text);

    // Legend: the five action colours, then what fill and ring mean.
    y += 4.0 * k;
    const int swatch = px(14);
    int swatch_x = x;
    for (const data::Action a : data::all_actions) {
      cv::rectangle(image, cv::Rect(swatch_x, static_cast<int>(y), swatch, swatch), bgr(action_colour(a)), cv::FILLED);
      draw_text_px(canvas, {static_cast<double>(swatch_x + swatch + px(4)), y + swatch - 1.0}, data::to_code(a), text);
      swatch_x += px(54);
    }
    cv::rectangle(image, cv::Rect(swatch_x, static_cast<int>(y), swatch, swatch), bgr(action_colour(std::nullopt)),
                  cv::FILLED);
    draw_text_px(canvas, {static_cast<double>(swatch_x + swatch + px(4)), y + swatch - 1.0}, "none", text);
    y += swatch + 8.0 * k;
    line("fill: predicted action, ring: true action", text, 14.0);

    line("ego's neighbours, nearest first:", heading, 4.0);
    line("max probability over the next 3 s", text, 10.0);
    if (neighbours.empty()) {
      line(ego != nullptr ? "no neighbour predicted" : "-", text);
      return;
    }
    // Column heads once; every row then holds five bars under them.
    const int column_width = (right - x - px(28)) / static_cast<int>(data::action_count);
    const int bars_left = x + px(28);
    const int bar_width = column_width - px(14);
    for (std::size_t a = 0; a < data::action_count; ++a) {
      TextStyle head = text;
      head.centred = true;
      draw_text_px(canvas, {bars_left + static_cast<double>(a) * column_width + 0.5 * bar_width, y + 6.0 * k},
                   data::to_code(data::all_actions[a]), head);
    }
    y += 16.0 * k;
    const int bar_height = px(28);
    const int row_height = px(14) + px(5) + bar_height + px(10);
    for (std::size_t row = 0; row < neighbours.size(); ++row) {
      if (y + row_height > height - px(8)) break;  // a small frame shows the nearest ones that fit
      const ReplayVehicle& v = *neighbours[row].vehicle;
      const std::string summary =
          v.predicted ? fmt::format("pred {}  true {}", v.predicted_sequence.empty() ? "-" : v.predicted_sequence,
                                    v.true_sequence.empty() ? "-" : v.true_sequence)
                      : std::string("no prediction yet");
      draw_text_px(canvas, {static_cast<double>(x), y + 12.0 * k}, fmt::format("{}", row + 1), heading);
      draw_text_px(canvas, {static_cast<double>(bars_left), y + 12.0 * k},
                   fmt::format("{} ({:.0f} m)  {}", v.id, neighbours[row].distance_m, summary), text);
      const int bar_top = static_cast<int>(y) + px(14) + px(5);
      for (std::size_t a = 0; a < data::action_count; ++a) {
        const int bar_x = bars_left + static_cast<int>(a) * column_width;
        const cv::Rect track(bar_x, bar_top, bar_width, bar_height);
        cv::rectangle(image, track, bgr(palette::light_grey), cv::FILLED);
        const double p = v.predicted ? std::clamp(v.class_probability[a], 0.0, 1.0) : 0.0;
        const int filled = static_cast<int>(std::lround(p * bar_height));
        if (filled > 0)
          cv::rectangle(image, cv::Rect(bar_x, bar_top + bar_height - filled, bar_width, filled),
                        bgr(action_colour(data::all_actions[a])), cv::FILLED);
        // The p = 0.5 mark (the replay's decision threshold).
        const int half = bar_top + bar_height / 2;
        cv::line(image, {bar_x - 2, half}, {bar_x + bar_width + 1, half}, bgr(palette::dark_grey), 1);
      }
      y += row_height;
    }
  }

  const map::LaneGraph* graph_;  // outlives the renderer (the writer's documented contract)
  ReplayVideoOptions options_;
  int map_width_px_ = 0;
  double frame_scale_ = 1.0;  // overlay_scale of a frame
  double text_scale_ = 1.0;   // panel sizes are for 720 px high frames
  double pixels_per_metre_ = 1.0;
  geometry::Point centre_ = geometry::Point::Zero();  // of the map area, world metres
  std::optional<Canvas> background_;
};

// IoError unless `path` is new or a regular file (a link is followed): a video never replaces a folder or device.
void require_regular_or_new(const fs::path& path, const char* what) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found || fs::is_regular_file(status)) return;
  throw IoError(fmt::format("cannot write the replay {} {}: it exists and is not a regular file", what, path.string()));
}

void require_folder_or_new(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found || fs::is_directory(status)) return;
  throw IoError(fmt::format("cannot write the replay frames into {}: it exists and is not a folder", path.string()));
}

std::optional<cv::VideoWriter> open_video(const fs::path& file, const char* codec, double fps, PixelSize size) {
  try {
    cv::VideoWriter writer(file.string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc(codec[0], codec[1], codec[2], codec[3]), fps, detail::to_cv(size));
    if (writer.isOpened()) return writer;
  } catch (const cv::Exception&) {  // a missing encoder is "not this codec", not an error
  }
  return std::nullopt;
}

}  // namespace

struct ReplayVideoWriter::State {
  State(const map::LaneGraph& graph, ReplayVideoOptions options) : renderer(graph, std::move(options)) {}

  FrameRenderer renderer;
  ReplayVideoOptions options;  // the progress callback and sizes (the renderer keeps its own copy for drawing)
  fs::path video_path;         // as given, for messages and the result
  fs::path video_target;       // links followed
  std::string codec;
  std::optional<cv::VideoWriter> video;
  fs::path video_temp_dir;  // a temporary folder beside the video, holding video.mp4 (ffmpeg picks the container by
                            // extension)
  fs::path video_temp_file;
  fs::path frames_dir;
  StagedOutputs staged_frames;
  fs::path frames_temp_dir;
  std::size_t frame_count = 0;
  bool finished = false;

  ~State() {
    if (video) video->release();
    if (!video_temp_dir.empty()) {
      std::error_code ec;
      fs::remove_all(video_temp_dir, ec);
    }
  }
};

ReplayVideoWriter::ReplayVideoWriter(fs::path video_path, const map::LaneGraph& graph, ReplayVideoOptions options) {
  options.validate();
  state_ = std::make_unique<State>(graph, options);
  State& s = *state_;
  s.options = std::move(options);
  s.video_path = std::move(video_path);
  s.frames_dir = s.options.frames_dir.empty() ? s.video_path.parent_path() / "frames" : s.options.frames_dir;

  if (!s.options.force_png_frames) {
    require_regular_or_new(s.video_path, "video");
    s.video_target = resolve_output_path(s.video_path);
    std::error_code ec;
    const fs::path folder = s.video_target.parent_path().empty() ? fs::path(".") : s.video_target.parent_path();
    fs::create_directories(folder, ec);
    if (ec)
      throw IoError(fmt::format("cannot write {}: cannot create its folder: {}", s.video_path.string(), ec.message()));
    remove_stale_temporaries(folder);
    s.video_temp_dir = temporary_name_for(s.video_target);
    fs::create_directory(s.video_temp_dir, ec);
    if (ec) throw IoError(fmt::format("cannot write {}: {}", s.video_path.string(), ec.message()));
    s.video_temp_file = s.video_temp_dir / "video.mp4";
    for (const char* codec : kCodecs) {
      s.video = open_video(s.video_temp_file, codec, s.options.frames_per_second, s.options.frame_size);
      if (s.video) {
        s.codec = codec;
        return;
      }
    }
    fs::remove_all(s.video_temp_dir, ec);
    s.video_temp_dir.clear();
    const std::string line = fmt::format(
        "replay video: OpenCV opens no MP4 codec (tried mp4v, avc1): writing PNG "
        "frames into {} instead",
        s.frames_dir.string());
    if (s.options.notice)
      s.options.notice(line);
    else
      std::fprintf(stderr, "%s\n", line.c_str());
  }
  require_folder_or_new(s.frames_dir);
  s.codec = "png";
  s.frames_temp_dir = s.staged_frames.replacement_folder(s.frames_dir);
}

ReplayVideoWriter::ReplayVideoWriter(ReplayVideoWriter&&) noexcept = default;
ReplayVideoWriter& ReplayVideoWriter::operator=(ReplayVideoWriter&&) noexcept = default;
ReplayVideoWriter::~ReplayVideoWriter() = default;

const std::string& ReplayVideoWriter::codec() const { return state_->codec; }

void ReplayVideoWriter::add(const ReplayFrame& frame) {
  State& s = *state_;
  if (s.finished) throw InternalError("replay video: add() after finish()");
  const Canvas canvas = s.renderer.draw(frame);
  ++s.frame_count;
  if (s.video) {
    s.video->write(image_of(canvas));
  } else {
    png::save_mat(image_of(canvas), s.frames_temp_dir / fmt::format("frame_{:06d}.png", s.frame_count));
  }
  if (s.options.progress) s.options.progress(s.frame_count, s.options.expected_frames);
}

ReplayVideoResult ReplayVideoWriter::finish() {
  State& s = *state_;
  if (s.finished) throw InternalError("replay video: finish() called twice");
  s.finished = true;
  if (s.frame_count == 0) throw ConfigError(fmt::format("replay video {}: no frame was added", s.video_path.string()));
  if (!s.video) {
    s.staged_frames.commit();
    return {s.frames_dir, s.frame_count, s.codec};
  }
  s.video->release();
  s.video.reset();
  std::error_code ec;
  if (!fs::is_regular_file(s.video_temp_file, ec) || fs::file_size(s.video_temp_file, ec) == 0)
    throw ExternalError(fmt::format("OpenCV wrote no video for {} ({} frames, codec {})", s.video_path.string(),
                                    s.frame_count, s.codec));
  // The target may have changed while the video was written: never rename over a folder or a device.
  require_regular_or_new(s.video_target, "video");
  fs::rename(s.video_temp_file, s.video_target, ec);
  if (ec) throw IoError(fmt::format("cannot rename the video into {}: {}", s.video_path.string(), ec.message()));
  fs::remove_all(s.video_temp_dir, ec);
  s.video_temp_dir.clear();
  return {s.video_path, s.frame_count, s.codec};
}

ReplayVideoResult render_replay_video(const fs::path& video_path, const map::LaneGraph& graph,
                                      const std::vector<ReplayFrame>& frames, ReplayVideoOptions options) {
  options.expected_frames = frames.size();
  ReplayVideoWriter writer(video_path, graph, std::move(options));
  for (const ReplayFrame& frame : frames) writer.add(frame);
  return writer.finish();
}

Canvas draw_replay_frame(const map::LaneGraph& graph, const ReplayFrame& frame, const ReplayVideoOptions& options) {
  FrameRenderer renderer(graph, options);
  return renderer.draw(frame);
}

std::string format_progress_bar(std::size_t done, std::size_t total, std::string_view unit, int bar_width) {
  if (total == 0) return fmt::format("{} {}", done, unit);
  const double fraction = std::min(1.0, static_cast<double>(done) / static_cast<double>(total));
  const int width = std::max(1, bar_width);
  const int filled = static_cast<int>(std::floor(fraction * width));
  return fmt::format("[{}{}] {:3.0f}% {}/{} {}", std::string(static_cast<std::size_t>(filled), '#'),
                     std::string(static_cast<std::size_t>(width - filled), '-'), 100.0 * fraction, done, total, unit);
}

}  // namespace actseq::render
