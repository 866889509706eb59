// The network's input drawn for people: the float layers of one sample as a labelled grid (rows = time frames,
// columns = layers), 0/1 layers in grey levels and signed layers in a diverging colour map, with a legend.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "actseq/render/canvas.hpp"

namespace actseq::render {

// What the layers are (render knows nothing of the predictor: the caller names rows and columns). The buffer is
// [row][column][y][x], rows * columns layers of resolution_px x resolution_px floats.
struct RasterGridLayout {
  int resolution_px = 128;
  std::vector<std::string> row_labels;          // one per frame: "t = -1.9 s"
  std::vector<std::string> column_labels;       // one per layer: "lanes", "target vx"
  std::vector<bool> signed_columns;             // per column: diverging colour map (velocities) instead of grey levels
  double signed_unit = 1.0;                     // a signed value v is shown as v * signed_unit in the legend ...
  std::string signed_unit_name = "";            // ... with this unit ("m/s")
  std::string unsigned_legend = "0..1 layers";  // legend labels of the grey scale ...
  std::string signed_legend = "signed layers";  // ... and of the diverging bar
  std::string title;                            // first line above the grid
  std::string subtitle;                         // second line (may be empty)
  void validate() const;                        // ConfigError: labels and flags per column, resolution 1..4096
};

struct RasterGridStyle {
  int cell_px = 0;  // side of one layer in the image; 0: the resolution scaled up to at least 192 px (integer factor)
  int max_side_px = 16384;
};

// The grid image. Unsigned layers: 0 white .. 1 black (values clamped to 0..1). Signed layers: blue (negative)
// .. white (0) .. vermillion (positive), symmetric about 0, scaled to the largest |value| of all signed layers
// (at least 0.1), which the legend states. Each cell has a thin frame and ticks at the centre of its sides (the
// raster's origin). Throws ConfigError when the layout is invalid or layers.size() does not match it.
Canvas draw_raster_grid(std::span<const float> layers, const RasterGridLayout& layout,
                        const RasterGridStyle& style = {});

// Where draw_raster_grid puts things (for callers that annotate the grid, and tests): the side of a cell and the
// image position of a cell's top-left pixel.
int raster_grid_cell_px(const RasterGridLayout& layout, const RasterGridStyle& style = {});
PixelPoint raster_grid_cell_corner(const RasterGridLayout& layout, const RasterGridStyle& style, std::size_t row,
                                   std::size_t column);

}  // namespace actseq::render
