#include "actseq/render/labelled_track_drawing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include "actseq/render/action_colours.hpp"
#include "actseq/render/canvas.hpp"
#include "actseq/render/draw.hpp"
#include "actseq/render/lane_graph_drawing.hpp"

namespace actseq::render {

namespace {

constexpr double kMarginM = 15.0;  // map shown around the track
constexpr int kImageSidePx = 1000;

}  // namespace

void save_labelled_track_png(const map::LaneGraph& graph, const data::Track& raw, const LabelledTrack& labels,
                             const std::filesystem::path& png) {
  geometry::BoundingBox box;
  for (const auto& s : raw.samples)
    if (std::isfinite(s.x_m) && std::isfinite(s.y_m)) box.extend(geometry::Point(s.x_m, s.y_m));
  if (box.empty()) box.extend(geometry::Point(0, 0));
  box.min -= geometry::Point(kMarginM, kMarginM);
  box.max += geometry::Point(kMarginM, kMarginM);
  Canvas canvas = Canvas::fitting(box, kImageSidePx);

  LaneGraphStyle lanes;
  lanes.draw_legend = false;  // one legend, below, says what the track colours mean
  draw_lane_graph(canvas, graph, lanes);

  // Assigned lanes, highlighted underneath the track.
  std::vector<map::LaneIndex> assigned;
  for (const auto& step : labels.steps)
    if (step.lane && std::find(assigned.begin(), assigned.end(), *step.lane) == assigned.end())
      assigned.push_back(*step.lane);
  draw_translucent(canvas, 0.45, [&](Canvas& layer) {
    for (map::LaneIndex lane : assigned) draw_polyline_m(layer, graph.lane(lane).centerline, palette::yellow, 2.5);
  });

  const double scale = overlay_scale(canvas);
  std::vector<geometry::Point> raw_points;
  for (const auto& s : raw.samples)
    if (std::isfinite(s.x_m) && std::isfinite(s.y_m)) raw_points.emplace_back(s.x_m, s.y_m);
  draw_points(canvas, raw_points, palette::dark_grey, 1.5 * scale);
  for (std::size_t k = 1; k < labels.steps.size(); ++k) {
    const std::array<geometry::Point, 2> segment{labels.steps[k - 1].position, labels.steps[k].position};
    draw_polyline(canvas, segment, action_colour(labels.steps[k].action), static_cast<int>(3 * scale));
  }
  for (const auto& step : labels.steps) {
    const geometry::Point p = step.position;
    draw_points(canvas, std::span<const geometry::Point>(&p, 1), action_colour(step.action), 2.5 * scale);
  }
  if (!labels.steps.empty()) {  // direction of travel at the end
    const auto& last = labels.steps.back();
    if (last.velocity.norm() > 0.5)
      draw_arrow_head(canvas, last.position, std::atan2(last.velocity.y(), last.velocity.x()), palette::black,
                      12 * scale);
  }

  const std::vector<LegendEntry> legend = {
      {"raw samples", palette::dark_grey, LegendSymbol::point},
      {"c  cruise", action_colour(data::Action::cruise), LegendSymbol::thick_line},
      {"tl turn left", action_colour(data::Action::turn_left), LegendSymbol::thick_line},
      {"tr turn right", action_colour(data::Action::turn_right), LegendSymbol::thick_line},
      {"ll change left", action_colour(data::Action::change_left), LegendSymbol::thick_line},
      {"lr change right", action_colour(data::Action::change_right), LegendSymbol::thick_line},
      {"not labelable", action_colour(std::nullopt), LegendSymbol::thick_line},
      {"assigned lanes", palette::yellow, LegendSymbol::patch},
  };
  const std::string title = labels.not_labelable_why
                                ? fmt::format("{}: not labelable", raw.id)
                                : fmt::format("{}: {}", raw.id, data::format_sequence(labels.ordered));
  const PixelSize size = legend_size(canvas, legend, title);
  draw_legend(canvas, legend, title, emptiest_corner(canvas, size));
  if (labels.not_labelable_why) {
    TextStyle style;
    style.height_px = 11 * scale;
    draw_text_px(canvas, PixelPoint{10 * scale, canvas.height_px() - 10 * scale}, *labels.not_labelable_why, style);
  } else {
    draw_scale_bar(canvas, Corner::bottom_left);
  }
  save_png(canvas, png);
}

}  // namespace actseq::render
