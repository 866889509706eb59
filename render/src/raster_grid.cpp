// Drawing a sample's input layers as a labelled grid (see raster_grid.hpp).
#include "actseq/render/raster_grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "actseq/core/error.hpp"
#include "actseq/render/draw.hpp"

namespace actseq::render {

namespace {

constexpr int kMargin = 16;
constexpr int kGap = 10;  // between cells
constexpr int kRowLabelWidth = 210;
constexpr int kTitleHeight = 58;   // two lines
constexpr int kHeaderHeight = 26;  // column labels
constexpr int kLegendHeight = 64;
constexpr int kTick = 5;  // origin ticks outside each cell
constexpr int kMinCellPx = 192;
constexpr double kMinSignedRange = 0.1;

Colour mix(Colour from, Colour to, double t) {
  const auto channel = [t](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + (static_cast<double>(b) - a) * t));
  };
  return {channel(from.r, to.r), channel(from.g, to.g), channel(from.b, to.b)};
}

// Diverging map: -1 blue, 0 white, +1 vermillion.
Colour diverging(double t) {
  t = std::clamp(t, -1.0, 1.0);
  return t < 0 ? mix(palette::white, palette::blue, -t) : mix(palette::white, palette::vermillion, t);
}

Colour grey_level(double v) {
  const double t = std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0;
  return mix(palette::white, palette::black, t);
}

void fill_rect(Canvas& canvas, int x0, int y0, int width, int height, Colour colour) {
  for (int y = std::max(0, y0); y < std::min(canvas.height_px(), y0 + height); ++y)
    for (int x = std::max(0, x0); x < std::min(canvas.width_px(), x0 + width); ++x) canvas.set_pixel(x, y, colour);
}

void frame_rect(Canvas& canvas, int x0, int y0, int width, int height, Colour colour) {
  fill_rect(canvas, x0 - 1, y0 - 1, width + 2, 1, colour);
  fill_rect(canvas, x0 - 1, y0 + height, width + 2, 1, colour);
  fill_rect(canvas, x0 - 1, y0 - 1, 1, height + 2, colour);
  fill_rect(canvas, x0 + width, y0 - 1, 1, height + 2, colour);
}

}  // namespace

void RasterGridLayout::validate() const {
  if (resolution_px < 1 || resolution_px > 4096)
    throw ConfigError(fmt::format("raster grid: resolution {} px out of 1..4096", resolution_px));
  if (row_labels.empty() || column_labels.empty()) throw ConfigError("raster grid: no rows or no columns");
  if (signed_columns.size() != column_labels.size())
    throw ConfigError(
        fmt::format("raster grid: {} signed flags for {} columns", signed_columns.size(), column_labels.size()));
  if (!std::isfinite(signed_unit) || signed_unit <= 0)
    throw ConfigError(fmt::format("raster grid: signed unit must be finite and > 0 (got {})", signed_unit));
}

int raster_grid_cell_px(const RasterGridLayout& layout, const RasterGridStyle& style) {
  if (style.cell_px < 0) throw ConfigError(fmt::format("raster grid: cell size {} px < 0", style.cell_px));
  if (style.cell_px > 0) return style.cell_px;
  const int resolution = std::max(1, layout.resolution_px);
  return resolution * std::max(1, (kMinCellPx + resolution - 1) / resolution);  // an integer zoom
}

PixelPoint raster_grid_cell_corner(const RasterGridLayout& layout, const RasterGridStyle& style, std::size_t row,
                                   std::size_t column) {
  const int cell = raster_grid_cell_px(layout, style);
  return {static_cast<double>(kMargin + kRowLabelWidth + static_cast<int>(column) * (cell + kGap)),
          static_cast<double>(kMargin + kTitleHeight + kHeaderHeight + static_cast<int>(row) * (cell + kGap))};
}

Canvas draw_raster_grid(std::span<const float> layers, const RasterGridLayout& layout, const RasterGridStyle& style) {
  layout.validate();
  const auto res = static_cast<std::size_t>(layout.resolution_px);
  const std::size_t rows = layout.row_labels.size();
  const std::size_t columns = layout.column_labels.size();
  const std::size_t per_layer = res * res;
  if (layers.size() != rows * columns * per_layer)
    throw ConfigError(fmt::format("raster grid: {} floats, the layout needs {} ({} x {} layers of {} x {})",
                                  layers.size(), rows * columns * per_layer, rows, columns, res, res));
  const int cell = raster_grid_cell_px(layout, style);

  double signed_range = kMinSignedRange;  // the largest |value| of the signed layers
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < columns; ++c) {
      if (!layout.signed_columns[c]) continue;
      const auto layer = layers.subspan((r * columns + c) * per_layer, per_layer);
      for (const float v : layer)
        if (std::isfinite(v)) signed_range = std::max(signed_range, static_cast<double>(std::abs(v)));
    }

  const int grid_x = kMargin + kRowLabelWidth;
  const int grid_y = kMargin + kTitleHeight + kHeaderHeight;
  const int width = grid_x + static_cast<int>(columns) * (cell + kGap) + kMargin;
  const int height = grid_y + static_cast<int>(rows) * (cell + kGap) + kLegendHeight + kMargin;
  geometry::BoundingBox world;
  world.extend(geometry::Point(0, 0));
  world.extend(geometry::Point(width, height));
  CanvasOptions options;
  options.margin_px = 0;
  options.max_side_px = style.max_side_px;
  options.background = palette::white;
  Canvas canvas = Canvas::at_resolution(world, 1.0, options);

  TextStyle title_style;
  title_style.height_px = 16;
  title_style.colour = palette::black;
  draw_text_px(canvas, {kMargin, kMargin + 18.0}, layout.title, title_style);
  TextStyle label_style;
  label_style.height_px = 12;
  draw_text_px(canvas, {kMargin, kMargin + 44.0}, layout.subtitle, label_style);

  for (std::size_t c = 0; c < columns; ++c) {
    TextStyle header = label_style;
    header.centred = true;
    header.colour = palette::black;
    const double x = grid_x + static_cast<double>(c) * (cell + kGap) + cell / 2.0;
    draw_text_px(canvas, {x, static_cast<double>(grid_y) - kHeaderHeight / 2.0}, layout.column_labels[c], header);
  }
  for (std::size_t r = 0; r < rows; ++r) {
    const int y0 = grid_y + static_cast<int>(r) * (cell + kGap);
    TextStyle row_style = label_style;
    row_style.colour = palette::black;
    draw_text_px(canvas, {kMargin, y0 + cell / 2.0 + 6}, layout.row_labels[r], row_style);
    for (std::size_t c = 0; c < columns; ++c) {
      const int x0 = grid_x + static_cast<int>(c) * (cell + kGap);
      const float* layer = layers.data() + (r * columns + c) * per_layer;
      const bool is_signed = layout.signed_columns[c];
      for (int y = 0; y < cell; ++y) {
        const std::size_t source_row = static_cast<std::size_t>(y) * res / static_cast<std::size_t>(cell);
        for (int x = 0; x < cell; ++x) {
          const std::size_t source_col = static_cast<std::size_t>(x) * res / static_cast<std::size_t>(cell);
          const double v = layer[source_row * res + source_col];
          canvas.set_pixel(x0 + x, y0 + y, is_signed ? diverging(v / signed_range) : grey_level(v));
        }
      }
      frame_rect(canvas, x0, y0, cell, cell, palette::mid_grey);
      // Ticks at the middle of each side: where the raster's origin (the target at t0) is.
      fill_rect(canvas, x0 + cell / 2, y0 - 1 - kTick, 1, kTick, palette::mid_grey);
      fill_rect(canvas, x0 + cell / 2, y0 + cell + 1, 1, kTick, palette::mid_grey);
      fill_rect(canvas, x0 - 1 - kTick, y0 + cell / 2, kTick, 1, palette::mid_grey);
      fill_rect(canvas, x0 + cell + 1, y0 + cell / 2, kTick, 1, palette::mid_grey);
    }
  }

  // Legend: the grey scale of the 0/1 layers, then the diverging bar of the signed ones.
  const int legend_y = grid_y + static_cast<int>(rows) * (cell + kGap) + 12;
  const int bar_height = 14;
  const int grey_width = 120;
  for (int x = 0; x < grey_width; ++x)
    fill_rect(canvas, grid_x + x, legend_y, 1, bar_height, grey_level(static_cast<double>(x) / (grey_width - 1)));
  frame_rect(canvas, grid_x, legend_y, grey_width, bar_height, palette::mid_grey);
  const double text_y = legend_y + bar_height + 18.0;
  draw_text_px(canvas, {static_cast<double>(grid_x), text_y}, "0", label_style);
  draw_text_px(canvas, {static_cast<double>(grid_x + grey_width - 8), text_y}, "1", label_style);
  draw_text_px(canvas, {static_cast<double>(grid_x + grey_width + 12), legend_y + bar_height - 1.0},
               layout.unsigned_legend, label_style);

  const int bar_x = grid_x + grey_width + 190;
  const int bar_width = 240;
  for (int x = 0; x < bar_width; ++x)
    fill_rect(canvas, bar_x + x, legend_y, 1, bar_height, diverging(2.0 * x / (bar_width - 1) - 1.0));
  frame_rect(canvas, bar_x, legend_y, bar_width, bar_height, palette::mid_grey);
  const double shown = signed_range * layout.signed_unit;
  const std::string unit = layout.signed_unit_name.empty() ? "" : " " + layout.signed_unit_name;
  draw_text_px(canvas, {static_cast<double>(bar_x), text_y}, fmt::format("-{:.1f}{}", shown, unit), label_style);
  TextStyle centred = label_style;
  centred.centred = true;
  draw_text_px(canvas, {bar_x + bar_width / 2.0, text_y - 5}, "0", centred);
  draw_text_px(canvas, {static_cast<double>(bar_x + bar_width - 70), text_y}, fmt::format("+{:.1f}{}", shown, unit),
               label_style);
  draw_text_px(canvas, {static_cast<double>(bar_x + bar_width + 12), legend_y + bar_height - 1.0}, layout.signed_legend,
               label_style);
  return canvas;
}

}  // namespace actseq::render
