#include "actseq/render/draw.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "actseq/core/error.hpp"
#include "opencv_view.hpp"

namespace actseq::render {

using detail::bgr;
using detail::image_of;

namespace {

// OpenCV draws with sub-pixel precision when coordinates are fixed point with this many fractional bits.
constexpr int kShift = 4;
constexpr double kScale = 1 << kShift;
// Far-off points are clamped so that fixed-point coordinates stay inside int; OpenCV clips the lines anyway.
constexpr double kMaxPixel = 1.0e7;

cv::Point fixed_point(const cv::Point2d& pixel) {
  const auto to_fixed = [](double v) {
    return static_cast<int>(std::lround(std::clamp(v, -kMaxPixel, kMaxPixel) * kScale));
  };
  return {to_fixed(pixel.x), to_fixed(pixel.y)};
}
cv::Point fixed_point(const PixelPoint& pixel) { return fixed_point(detail::to_cv(pixel)); }

std::vector<cv::Point> fixed_points(const Canvas& canvas, std::span<const geometry::Point> points) {
  std::vector<cv::Point> out;
  out.reserve(points.size());
  for (const geometry::Point& p : points) out.push_back(fixed_point(canvas.to_pixel(p)));
  return out;
}

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

double font_scale_for(double height_px) {
  static const double unit_height = [] {
    int baseline = 0;
    return static_cast<double>(cv::getTextSize("H", kFont, 1.0, 1, &baseline).height);
  }();
  return height_px / unit_height;
}

int font_thickness_for(double height_px) { return std::max(1, static_cast<int>(std::lround(height_px / 12.0))); }

cv::Size text_size(std::string_view text, double height_px) {
  int baseline = 0;
  return cv::getTextSize(std::string(text), kFont, font_scale_for(height_px), font_thickness_for(height_px), &baseline);
}

// Top-left corner of a w x h box placed in `corner`, `inset_px` away from the image edges.
cv::Point corner_origin(const Canvas& canvas, Corner corner, int w, int h, int inset_px) {
  const bool right = corner == Corner::top_right || corner == Corner::bottom_right;
  const bool bottom = corner == Corner::bottom_left || corner == Corner::bottom_right;
  return {right ? canvas.width_px() - inset_px - w : inset_px, bottom ? canvas.height_px() - inset_px - h : inset_px};
}

void draw_panel(Canvas& canvas, const cv::Rect& box) {
  draw_translucent(canvas, 0.85, [&](Canvas& layer) {
    cv::rectangle(image_of(layer), box, bgr(palette::white), cv::FILLED, cv::LINE_8);
  });
  cv::rectangle(image_of(canvas), box, bgr(palette::mid_grey), 1, cv::LINE_8);
}

}  // namespace

void draw_polyline(Canvas& canvas, std::span<const geometry::Point> points, Colour colour, int thickness_px) {
  if (points.empty()) return;
  const std::vector<cv::Point> pixels = fixed_points(canvas, points);
  const int thickness = std::max(1, thickness_px);
  if (pixels.size() == 1) {  // a single point: a dot of the line's width
    cv::circle(image_of(canvas), pixels.front(), static_cast<int>(thickness * kScale / 2), bgr(colour), cv::FILLED,
               cv::LINE_AA, kShift);
    return;
  }
  cv::polylines(image_of(canvas), pixels, false, bgr(colour), thickness, cv::LINE_AA, kShift);
}

void draw_polyline_m(Canvas& canvas, std::span<const geometry::Point> points, Colour colour, double width_m) {
  draw_polyline(canvas, points, colour, static_cast<int>(std::lround(width_m * canvas.pixels_per_metre())));
}

void draw_band(Canvas& canvas, std::span<const geometry::Point> points, Colour colour, double width_m) {
  if (points.size() < 2 || !(width_m > 0)) return;
  const double half = 0.5 * width_m;
  std::vector<cv::Point> outline(2 * points.size());
  const auto unit_normal = [&](std::size_t segment) -> geometry::Point {
    const geometry::Point d = points[segment + 1] - points[segment];
    const double n = d.norm();
    return n > 0 ? geometry::Point(-d.y() / n, d.x() / n) : geometry::Point(0, 0);
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    geometry::Point normal;
    if (i == 0) {
      normal = unit_normal(0);
    } else if (i + 1 == points.size()) {
      normal = unit_normal(i - 1);
    } else {
      // Mitre: the bisector of the two segment normals, lengthened so both edges stay `half` away (capped at 2x).
      const geometry::Point a = unit_normal(i - 1);
      const geometry::Point b = unit_normal(i);
      const geometry::Point sum = a + b;
      const double cos_half = sum.norm() / 2.0;
      normal =
          cos_half > 0.5 ? geometry::Point(sum / (2.0 * cos_half * cos_half)) : geometry::Point(sum.normalized() * 2.0);
      if (!normal.allFinite()) normal = a;
    }
    outline[i] = fixed_point(canvas.to_pixel(points[i] + normal * half));
    outline[2 * points.size() - 1 - i] = fixed_point(canvas.to_pixel(points[i] - normal * half));
  }
  const cv::Point* polygon = outline.data();
  const int count = static_cast<int>(outline.size());
  cv::fillPoly(image_of(canvas), &polygon, &count, 1, bgr(colour), cv::LINE_AA, kShift);
}

void draw_points(Canvas& canvas, std::span<const geometry::Point> points, Colour colour, double radius_px) {
  const int radius = std::max(1, static_cast<int>(std::lround(radius_px * kScale)));
  for (const geometry::Point& p : points)
    cv::circle(image_of(canvas), fixed_point(canvas.to_pixel(p)), radius, bgr(colour), cv::FILLED, cv::LINE_AA, kShift);
}

void draw_arrow_head(Canvas& canvas, const geometry::Point& tip, double heading_rad, Colour colour, double length_px) {
  const cv::Point2d tip_px = detail::to_cv(canvas.to_pixel(tip));
  const cv::Point2d forward(std::cos(heading_rad), -std::sin(heading_rad));  // image rows grow downwards
  const cv::Point2d sideways(-forward.y, forward.x);
  const cv::Point2d base = tip_px - forward * length_px;
  const double half_width = 0.45 * length_px;
  const std::array<cv::Point, 3> corners{fixed_point(tip_px), fixed_point(base + sideways * half_width),
                                         fixed_point(base - sideways * half_width)};
  cv::fillConvexPoly(image_of(canvas), corners.data(), 3, bgr(colour), cv::LINE_AA, kShift);
}

void draw_arrow(Canvas& canvas, const geometry::Point& tail, const geometry::Point& head, Colour colour,
                int thickness_px, double head_length_px) {
  const geometry::Point delta = head - tail;
  const double length_px = delta.norm() * canvas.pixels_per_metre();
  if (length_px <= 0) return;
  // The shaft stops inside the head, so a thick shaft does not poke through the tip.
  const double shaft_fraction = std::max(0.0, 1.0 - 0.6 * head_length_px / length_px);
  const std::array<geometry::Point, 2> shaft{tail, tail + delta * shaft_fraction};
  draw_polyline(canvas, shaft, colour, thickness_px);
  draw_arrow_head(canvas, head, std::atan2(delta.y(), delta.x()), colour, std::min(head_length_px, length_px));
}

void draw_text_px(Canvas& canvas, const PixelPoint& anchor_px, std::string_view text, const TextStyle& style) {
  if (text.empty()) return;
  const double scale = font_scale_for(style.height_px);
  const int thickness = font_thickness_for(style.height_px);
  cv::Point2d origin = detail::to_cv(anchor_px);
  if (style.centred) {
    const cv::Size size = text_size(text, style.height_px);
    origin += cv::Point2d(-size.width / 2.0, size.height / 2.0);
  }
  const cv::Point at(static_cast<int>(std::lround(std::clamp(origin.x, -kMaxPixel, kMaxPixel))),
                     static_cast<int>(std::lround(std::clamp(origin.y, -kMaxPixel, kMaxPixel))));
  const std::string owned(text);
  if (style.halo)
    cv::putText(image_of(canvas), owned, at, kFont, scale, bgr(style.halo_colour), thickness + 3, cv::LINE_AA);
  cv::putText(image_of(canvas), owned, at, kFont, scale, bgr(style.colour), thickness, cv::LINE_AA);
}

void draw_text(Canvas& canvas, const geometry::Point& anchor, std::string_view text, const TextStyle& style) {
  draw_text_px(canvas, canvas.to_pixel(anchor), text, style);
}

double overlay_scale(const Canvas& canvas) {
  const int longest = std::max(canvas.width_px(), canvas.height_px());
  return std::clamp(longest / 1000.0, 1.0, 3.0);
}

void draw_translucent(Canvas& canvas, double opacity, const std::function<void(Canvas&)>& draw) {
  if (!(opacity >= 0.0 && opacity <= 1.0)) throw ConfigError(fmt::format("opacity must be in [0, 1], got {}", opacity));
  Canvas layer = canvas.clone();
  draw(layer);
  cv::Mat image = image_of(canvas);  // blended in place
  cv::addWeighted(image_of(layer), opacity, image, 1.0 - opacity, 0.0, image);
}

namespace {

// Sizes of the legend's parts, in pixels, for one canvas.
struct LegendLayout {
  double text_height;
  int padding, row_height, symbol_width, symbol_gap, inset;
  cv::Size size;
};

LegendLayout legend_layout(const Canvas& canvas, const std::vector<LegendEntry>& entries, std::string_view title) {
  const double k = overlay_scale(canvas);
  const auto px = [k](double size) { return static_cast<int>(std::lround(size * k)); };
  LegendLayout layout{12.0 * k, px(10), px(22), px(30), px(10), px(12), {}};
  int text_width = title.empty() ? 0 : text_size(title, layout.text_height).width;
  for (const LegendEntry& e : entries)
    text_width =
        std::max(text_width, layout.symbol_width + layout.symbol_gap + text_size(e.label, layout.text_height).width);
  const int rows = static_cast<int>(entries.size()) + (title.empty() ? 0 : 1);
  layout.size = {text_width + 2 * layout.padding, rows * layout.row_height + 2 * layout.padding - px(6)};
  return layout;
}

struct ScaleBarLayout {
  double length_m;
  int bar_px;
  std::string label;
  double text_height;
  int padding, inset, thickness, tick;
  cv::Size size;
};

// Largest 1/2/5 x 10^k metres not longer than a fifth of the image.
ScaleBarLayout scale_bar_layout(const Canvas& canvas) {
  const double target_m = 0.2 * canvas.width_px() * canvas.metres_per_pixel();
  double length_m = std::pow(10.0, std::floor(std::log10(target_m)));
  for (const double step : {5.0, 2.0})
    if (length_m * step <= target_m) {
      length_m *= step;
      break;
    }
  const double k = overlay_scale(canvas);
  const auto px = [k](double size) { return static_cast<int>(std::lround(size * k)); };
  ScaleBarLayout layout{length_m,
                        static_cast<int>(std::lround(length_m * canvas.pixels_per_metre())),
                        length_m >= 1000 ? fmt::format("{:g} km", length_m / 1000) : fmt::format("{:g} m", length_m),
                        11.0 * k,
                        px(8),
                        px(12),
                        px(2),
                        px(5),
                        {}};
  layout.size = {layout.bar_px + text_size(layout.label, layout.text_height).width + 3 * layout.padding, px(26)};
  return layout;
}

}  // namespace

PixelSize legend_size(const Canvas& canvas, const std::vector<LegendEntry>& entries, std::string_view title) {
  return detail::from_cv(legend_layout(canvas, entries, title).size);
}

PixelSize scale_bar_size(const Canvas& canvas) { return detail::from_cv(scale_bar_layout(canvas).size); }

Corner emptiest_corner(const Canvas& canvas, PixelSize box, std::span<const Corner> candidates) {
  const int inset = static_cast<int>(std::lround(12 * overlay_scale(canvas)));
  std::optional<Corner> best;
  long best_covered = 0;
  for (const Corner corner : candidates) {
    const cv::Point origin = corner_origin(canvas, corner, box.width, box.height, inset);
    const cv::Rect area = cv::Rect(origin, detail::to_cv(box)) & cv::Rect(0, 0, canvas.width_px(), canvas.height_px());
    long covered = 0;
    for (int row = area.y; row < area.y + area.height; ++row)
      for (int column = area.x; column < area.x + area.width; ++column)
        covered += canvas.pixel(column, row) != canvas.background();
    if (!best || covered < best_covered) {
      best = corner;
      best_covered = covered;
    }
  }
  return best.value_or(Corner::top_left);
}

void draw_legend(Canvas& canvas, const std::vector<LegendEntry>& entries, std::string_view title, Corner corner) {
  if (entries.empty() && title.empty()) return;
  const LegendLayout layout = legend_layout(canvas, entries, title);
  const double text_height = layout.text_height;
  const int padding = layout.padding;
  const int row_height = layout.row_height;
  const int symbol_width = layout.symbol_width;
  const int symbol_gap = layout.symbol_gap;
  const double k = overlay_scale(canvas);
  const auto px = [k](double size) { return static_cast<int>(std::lround(size * k)); };
  const cv::Point origin = corner_origin(canvas, corner, layout.size.width, layout.size.height, layout.inset);
  draw_panel(canvas, cv::Rect(origin, layout.size));

  TextStyle label_style;
  label_style.halo = false;
  label_style.height_px = text_height;
  int row_centre = origin.y + padding + row_height / 2 - px(3);
  const int x = origin.x + padding;
  if (!title.empty()) {
    TextStyle title_style = label_style;
    title_style.colour = palette::black;
    draw_text_px(canvas, {static_cast<double>(x), row_centre + text_height / 2}, title, title_style);
    row_centre += row_height;
  }
  for (const LegendEntry& e : entries) {
    const cv::Point left(x, row_centre);
    const cv::Point right(x + symbol_width, row_centre);
    switch (e.symbol) {
      case LegendSymbol::line:
        cv::line(image_of(canvas), left, right, bgr(e.colour), px(2), cv::LINE_AA);
        break;
      case LegendSymbol::thick_line:
        cv::line(image_of(canvas), left, right, bgr(e.colour), px(6), cv::LINE_AA);
        break;
      case LegendSymbol::patch:
        cv::rectangle(image_of(canvas), cv::Rect(x, row_centre - px(7), symbol_width, px(14)), bgr(e.colour),
                      cv::FILLED);
        break;
      case LegendSymbol::point:
        cv::circle(image_of(canvas), (left + right) / 2, px(4), bgr(e.colour), cv::FILLED, cv::LINE_AA);
        break;
    }
    draw_text_px(canvas, {static_cast<double>(x + symbol_width + symbol_gap), row_centre + text_height / 2}, e.label,
                 label_style);
    row_centre += row_height;
  }
}

void draw_scale_bar(Canvas& canvas, Corner corner) {
  const ScaleBarLayout layout = scale_bar_layout(canvas);
  if (layout.bar_px < 4) return;
  const cv::Point origin = corner_origin(canvas, corner, layout.size.width, layout.size.height, layout.inset);
  draw_panel(canvas, cv::Rect(origin, layout.size));
  const int y = origin.y + layout.size.height / 2 + layout.thickness + 1;
  const int x0 = origin.x + layout.padding;
  const int x1 = x0 + layout.bar_px;
  const cv::Scalar ink = bgr(palette::black);
  cv::line(image_of(canvas), {x0, y}, {x1, y}, ink, layout.thickness, cv::LINE_8);
  cv::line(image_of(canvas), {x0, y - layout.tick}, {x0, y}, ink, layout.thickness, cv::LINE_8);
  cv::line(image_of(canvas), {x1, y - layout.tick}, {x1, y}, ink, layout.thickness, cv::LINE_8);
  TextStyle style;
  style.halo = false;
  style.height_px = layout.text_height;
  style.colour = palette::black;
  draw_text_px(canvas, {static_cast<double>(x1 + layout.padding), static_cast<double>(y)}, layout.label, style);
}

}  // namespace actseq::render
