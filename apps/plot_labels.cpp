#include "plot_labels.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/render/canvas.hpp"
#include "actseq/render/draw.hpp"
#include "actseq/render/lane_graph_drawing.hpp"

namespace actseq::cli {

namespace {

// Action colours: turns as the lane-graph drawing colours turn lanes (left blue, right vermillion).
render::Colour action_colour(std::optional<data::Action> action) {
  if (!action) return render::palette::mid_grey;  // unlabelable
  switch (*action) {
    case data::Action::cruise:
      return render::palette::bluish_green;
    case data::Action::turn_left:
      return render::palette::blue;
    case data::Action::turn_right:
      return render::palette::vermillion;
    case data::Action::change_left:
      return render::palette::orange;
    case data::Action::change_right:
      return render::palette::reddish_purple;
  }
  return render::palette::black;
}

constexpr double kMarginM = 15.0;  // map shown around the track
constexpr int kImageSidePx = 1000;

std::string safe_file_name(const std::string& id) {
  std::string out = id;
  for (char& ch : out)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.')) ch = '_';
  return out.empty() ? "track" : out;
}

}  // namespace

void plot_track_labels(const map::LaneGraph& graph, const data::Track& raw, const labeler::TrackLabels& labels,
                       const std::filesystem::path& png) {
  geometry::BoundingBox box;
  for (const auto& s : raw.samples)
    if (std::isfinite(s.x_m) && std::isfinite(s.y_m)) box.extend(geometry::Point(s.x_m, s.y_m));
  if (box.empty()) box.extend(geometry::Point(0, 0));
  box.min -= geometry::Point(kMarginM, kMarginM);
  box.max += geometry::Point(kMarginM, kMarginM);
  render::Canvas canvas = render::Canvas::fitting(box, kImageSidePx);

  render::LaneGraphStyle lanes;
  lanes.draw_legend = false;  // one legend, below, says what the track colours mean
  render::draw_lane_graph(canvas, graph, lanes);

  // Assigned lanes, highlighted underneath the track.
  std::vector<map::LaneIndex> assigned;
  for (const auto& step : labels.steps)
    if (step.lane && std::find(assigned.begin(), assigned.end(), *step.lane) == assigned.end())
      assigned.push_back(*step.lane);
  render::draw_translucent(canvas, 0.45, [&](render::Canvas& layer) {
    for (map::LaneIndex lane : assigned)
      render::draw_polyline_m(layer, graph.lane(lane).centerline, render::palette::yellow, 2.5);
  });

  const double scale = render::overlay_scale(canvas);
  std::vector<geometry::Point> raw_points;
  for (const auto& s : raw.samples)
    if (std::isfinite(s.x_m) && std::isfinite(s.y_m)) raw_points.emplace_back(s.x_m, s.y_m);
  render::draw_points(canvas, raw_points, render::palette::dark_grey, 1.5 * scale);
  for (std::size_t k = 1; k < labels.steps.size(); ++k) {
    const std::array<geometry::Point, 2> segment{labels.steps[k - 1].state.position, labels.steps[k].state.position};
    render::draw_polyline(canvas, segment, action_colour(labels.steps[k].action), static_cast<int>(3 * scale));
  }
  for (const auto& step : labels.steps) {
    const geometry::Point p = step.state.position;
    render::draw_points(canvas, std::span<const geometry::Point>(&p, 1), action_colour(step.action), 2.5 * scale);
  }
  if (!labels.steps.empty()) {  // direction of travel at the end
    const auto& last = labels.steps.back().state;
    if (last.speed_mps() > 0.5)
      render::draw_arrow_head(canvas, last.position, std::atan2(last.velocity.y(), last.velocity.x()),
                              render::palette::black, 12 * scale);
  }

  const std::vector<render::LegendEntry> legend = {
      {"raw samples", render::palette::dark_grey, render::LegendSymbol::point},
      {"c  cruise", action_colour(data::Action::cruise), render::LegendSymbol::thick_line},
      {"tl turn left", action_colour(data::Action::turn_left), render::LegendSymbol::thick_line},
      {"tr turn right", action_colour(data::Action::turn_right), render::LegendSymbol::thick_line},
      {"ll change left", action_colour(data::Action::change_left), render::LegendSymbol::thick_line},
      {"lr change right", action_colour(data::Action::change_right), render::LegendSymbol::thick_line},
      {"not labelable", action_colour(std::nullopt), render::LegendSymbol::thick_line},
      {"assigned lanes", render::palette::yellow, render::LegendSymbol::patch},
  };
  const std::string title = labels.labelable ? fmt::format("{}: {}", raw.id, data::format_sequence(labels.ordered))
                                             : fmt::format("{}: not labelable", raw.id);
  const render::PixelSize size = render::legend_size(canvas, legend, title);
  render::draw_legend(canvas, legend, title, render::emptiest_corner(canvas, size));
  if (!labels.labelable) {
    render::TextStyle style;
    style.height_px = 11 * scale;
    render::draw_text_px(canvas, {10 * scale, canvas.height_px() - 10 * scale}, labels.reason_detail, style);
  } else {
    render::draw_scale_bar(canvas, render::Corner::bottom_left);
  }
  render::save_png(canvas, png);
}

std::size_t plot_scene_labels(const map::LaneGraph& graph, const data::Scene& scene,
                              std::span<const labeler::TrackLabels> labels, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create the plot folder: {}", dir.string(), ec.message()));
  std::size_t written = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto index = scene.find(labels[i].track_id);
    if (!index) continue;  // labels always come from the scene; nothing to draw otherwise
    plot_track_labels(graph, scene.track(*index), labels[i],
                      dir / fmt::format("{:04d}_{}.png", i, safe_file_name(labels[i].track_id)));
    ++written;
  }
  return written;
}

}  // namespace actseq::cli
