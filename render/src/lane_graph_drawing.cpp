#include "actseq/render/lane_graph_drawing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/render/draw.hpp"

namespace actseq::render {

void LaneGraphStyle::validate() const {
  if (!(intersection_opacity >= 0 && intersection_opacity <= 1))
    throw ConfigError(fmt::format("intersection opacity must be in [0, 1], got {}", intersection_opacity));
  if (centerline_px < 1) throw ConfigError(fmt::format("centerline width must be >= 1 px, got {}", centerline_px));
  if (!(arrow_spacing_px > 0)) throw ConfigError(fmt::format("arrow spacing must be > 0 px, got {}", arrow_spacing_px));
  if (!(arrow_length_px > 0)) throw ConfigError(fmt::format("arrow length must be > 0 px, got {}", arrow_length_px));
}

namespace {

Colour centerline_colour(const map::Lane& lane, const LaneGraphStyle& style) {
  switch (lane.turn) {
    case map::TurnDirection::left:
      return style.left_turn;
    case map::TurnDirection::right:
      return style.right_turn;
    case map::TurnDirection::uturn:
      return style.uturn;
    case map::TurnDirection::none:
      break;
  }
  return style.straight;
}

bool overlaps(const geometry::BoundingBox& a, const geometry::BoundingBox& b) {
  return (a.min.array() <= b.max.array()).all() && (b.min.array() <= a.max.array()).all();
}

// Arrows every `spacing` along the lane, offset by half a spacing so that consecutive lanes do not
// bunch arrows at their shared end; a lane shorter than that gets one arrow in its middle.
void draw_direction_arrows(Canvas& canvas, const map::Lane& lane, Colour colour, double spacing_m, double length_px) {
  const double length_m = lane.length_m();
  const double arrow_m = length_px * canvas.metres_per_pixel();
  if (length_m < 2 * arrow_m) return;
  std::vector<double> positions;
  for (double s = 0.5 * spacing_m; s + 0.5 * arrow_m < length_m; s += spacing_m) positions.push_back(s);
  if (positions.empty()) positions.push_back(0.5 * length_m);
  for (const double s : positions) {
    const double tip_s = std::min(s + 0.5 * arrow_m, length_m);
    const geometry::Point tip = geometry::point_at(lane.centerline, lane.arc_length_m, tip_s);
    draw_arrow_head(canvas, tip, geometry::heading_at(lane.centerline, lane.arc_length_m, s), colour, length_px);
  }
}

}  // namespace

std::size_t draw_lane_graph(Canvas& canvas, const map::LaneGraph& graph, const LaneGraphStyle& style) {
  style.validate();
  geometry::BoundingBox view = canvas.visible_world();
  std::vector<const map::Lane*> visible;
  double widest_m = 0;
  for (const map::Lane& lane : graph.lanes()) widest_m = std::max(widest_m, lane.width_m);
  view.min.array() -= widest_m;
  view.max.array() += widest_m;
  for (const map::Lane& lane : graph.lanes())
    if (overlaps(lane.bounds, view)) visible.push_back(&lane);
  // Turn lanes last, so they stay visible where they overlap straight lanes.
  std::stable_partition(visible.begin(), visible.end(),
                        [](const map::Lane* lane) { return lane->turn == map::TurnDirection::none; });

  const double ppm = canvas.pixels_per_metre();
  const double k = overlay_scale(canvas);  // large images get proportionally bolder strokes
  const auto lane_width_px = [&](const map::Lane& lane) { return lane.width_m * ppm; };

  if (style.draw_road_surface) {
    for (const map::Lane* lane : visible)
      // Half a pixel extra on each side closes the antialiased seams between neighbouring lanes.
      if (lane_width_px(*lane) >= 2.0)
        draw_band(canvas, lane->centerline, style.road_surface, lane->width_m + canvas.metres_per_pixel());
  }

  const bool any_intersection =
      std::any_of(visible.begin(), visible.end(), [](const map::Lane* lane) { return lane->in_intersection; });
  if (any_intersection && style.intersection_opacity > 0) {
    draw_translucent(canvas, style.intersection_opacity, [&](Canvas& layer) {
      // At least 4 px wide, so intersections remain visible on a zoomed-out city map.
      const double min_width_m = 4.0 * layer.metres_per_pixel();
      for (const map::Lane* lane : visible)
        if (lane->in_intersection)
          draw_band(layer, lane->centerline, style.intersection, std::max(lane->width_m, min_width_m));
    });
  }

  // Each lane's arrows right after its centerline, so turn lanes (drawn last) stay on top of straight lanes' arrows.
  const double arrow_spacing_m = style.arrow_spacing_px * k / ppm;
  const int centerline_px = static_cast<int>(std::lround(style.centerline_px * k));
  for (const map::Lane* lane : visible) {
    const double width_px = lane_width_px(*lane);
    const Colour colour = centerline_colour(*lane, style);
    // Thin centerlines when lanes are only a few pixels wide, so neighbouring lanes do not merge.
    const int thickness = std::clamp(static_cast<int>(width_px / 4.0), 1, centerline_px);
    draw_polyline(canvas, lane->centerline, colour, thickness);
    if (style.draw_arrows && width_px >= 2.5) {  // narrower lanes are too small to read arrows on
      const double arrow_px = std::clamp(0.8 * width_px, 4.0, style.arrow_length_px * k);
      draw_direction_arrows(canvas, *lane, colour, arrow_spacing_m, arrow_px);
    }
  }

  if (style.draw_lane_ids) {
    TextStyle id_style;
    id_style.height_px = 9.0 * k;
    id_style.centred = true;
    for (const map::Lane* lane : visible) {
      id_style.colour = centerline_colour(*lane, style);
      const geometry::Point middle = geometry::point_at(lane->centerline, lane->arc_length_m, 0.5 * lane->length_m());
      draw_text(canvas, middle, lane->external_id, id_style);
    }
  }

  // Overlays go where they hide the least of the map.
  std::optional<Corner> legend_corner;
  // On thumbnails a legend would cover most of the map.
  const bool room_for_legend = canvas.width_px() >= 320 && canvas.height_px() >= 240;
  if (style.draw_legend && room_for_legend) {
    const auto any_turn = [&](map::TurnDirection turn) {
      return std::any_of(visible.begin(), visible.end(), [&](const map::Lane* lane) { return lane->turn == turn; });
    };
    std::vector<LegendEntry> entries{{"lane (arrow: direction)", style.straight, LegendSymbol::line}};
    if (any_turn(map::TurnDirection::left)) entries.push_back({"left turn", style.left_turn, LegendSymbol::line});
    if (any_turn(map::TurnDirection::right)) entries.push_back({"right turn", style.right_turn, LegendSymbol::line});
    if (any_turn(map::TurnDirection::uturn)) entries.push_back({"u-turn", style.uturn, LegendSymbol::line});
    if (any_intersection) {
      // The patch shows the blended colour, as it appears over the road surface.
      const auto blend = [&](std::uint8_t over, std::uint8_t under) {
        return static_cast<std::uint8_t>(
            std::lround(style.intersection_opacity * over + (1 - style.intersection_opacity) * under));
      };
      const Colour patch{blend(style.intersection.r, style.road_surface.r),
                         blend(style.intersection.g, style.road_surface.g),
                         blend(style.intersection.b, style.road_surface.b)};
      entries.push_back({"intersection", patch, LegendSymbol::patch});
    }
    legend_corner = emptiest_corner(canvas, legend_size(canvas, entries, style.legend_title));
    draw_legend(canvas, entries, style.legend_title, *legend_corner);
  }
  if (style.draw_scale_bar) {
    // The bottom corners first (where readers look for a scale), never the legend's.
    std::vector<Corner> free_corners;
    for (const Corner c : {Corner::bottom_left, Corner::bottom_right, Corner::top_left, Corner::top_right})
      if (c != legend_corner) free_corners.push_back(c);
    draw_scale_bar(canvas, emptiest_corner(canvas, scale_bar_size(canvas), free_corners));
  }

  return visible.size();
}

}  // namespace actseq::render
