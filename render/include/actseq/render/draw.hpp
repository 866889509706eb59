// Drawing primitives in world coordinates (lines, points, arrows, text) and pixel-space overlays (legend, scale bar).
#pragma once

#include <array>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/render/canvas.hpp"

namespace actseq::render {

// Antialiased polyline through world points; `thickness_px` is in pixels (>= 1).
void draw_polyline(Canvas& canvas, std::span<const geometry::Point> points, Colour colour, int thickness_px = 1);
// Same, with the stroke width given in metres (road surfaces, lane widths); at least one pixel wide.
void draw_polyline_m(Canvas& canvas, std::span<const geometry::Point> points, Colour colour, double width_m);
// A strip `width_m` wide along the polyline, flat at both ends (lane surfaces: neighbouring and consecutive lanes
// tile without the round caps of thick lines). Mitred at vertices; meant for lanes, not hairpins.
void draw_band(Canvas& canvas, std::span<const geometry::Point> points, Colour colour, double width_m);
// Filled discs of `radius_px` at each point.
void draw_points(Canvas& canvas, std::span<const geometry::Point> points, Colour colour, double radius_px = 2.0);
// Filled triangular arrow head at `tip`, pointing along `heading_rad` (world frame, from +x, CCW).
void draw_arrow_head(Canvas& canvas, const geometry::Point& tip, double heading_rad, Colour colour,
                     double length_px = 8.0);
// Line from `tail` to `head` with an arrow head (velocities, directions).
void draw_arrow(Canvas& canvas, const geometry::Point& tail, const geometry::Point& head, Colour colour,
                int thickness_px = 1, double head_length_px = 8.0);

struct TextStyle {
  Colour colour = palette::dark_grey;
  double height_px = 12.0;  // cap height
  bool centred = false;     // centre on the anchor instead of starting there
  bool halo = true;         // light outline so text stays readable over lines
  Colour halo_colour = palette::white;
};
// Text anchored at a world point (bottom-left of the text, or its centre when style.centred).
void draw_text(Canvas& canvas, const geometry::Point& anchor, std::string_view text, const TextStyle& style = {});
// Text anchored at an image position (titles, annotations outside the world frame).
void draw_text_px(Canvas& canvas, const PixelPoint& anchor_px, std::string_view text, const TextStyle& style = {});

// Draws with `draw` on a copy of the canvas, then blends it back at `opacity` (0..1): overlapping strokes
// of one layer do not darken each other, as they would if each were blended on its own.
void draw_translucent(Canvas& canvas, double opacity, const std::function<void(Canvas&)>& draw);

// Size factor for overlays and fixed-pixel strokes, so large images stay legible when shown scaled down:
// 1 up to a 1000 px longest side, then growing with the image, at most 3.
double overlay_scale(const Canvas& canvas);

enum class LegendSymbol { line, thick_line, patch, point };
struct LegendEntry {
  std::string label;
  Colour colour;
  LegendSymbol symbol = LegendSymbol::line;
};
enum class Corner { top_left, top_right, bottom_left, bottom_right };
// A boxed legend in one corner of the image (sized by overlay_scale); `title` may be empty.
void draw_legend(Canvas& canvas, const std::vector<LegendEntry>& entries, std::string_view title = {},
                 Corner corner = Corner::top_left);
// Pixel sizes of what draw_legend / draw_scale_bar would draw, to choose a corner first.
PixelSize legend_size(const Canvas& canvas, const std::vector<LegendEntry>& entries, std::string_view title = {});
PixelSize scale_bar_size(const Canvas& canvas);
inline constexpr std::array<Corner, 4> all_corners{Corner::top_left, Corner::top_right, Corner::bottom_left,
                                                   Corner::bottom_right};
// The candidate corner where a box of `box` pixels would hide the fewest already drawn (non-background) pixels;
// ties go to the earlier candidate.
Corner emptiest_corner(const Canvas& canvas, PixelSize box, std::span<const Corner> candidates = all_corners);
// A bar of a round length (1, 2 or 5 x 10^k m) about a fifth of the image width.
void draw_scale_bar(Canvas& canvas, Corner corner = Corner::bottom_left);

}  // namespace actseq::render
