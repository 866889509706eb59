// The raster grid (what `actseq raster` draws): each layer in its cell, 0/1 layers in grey levels, signed layers in
// the diverging map scaled to their largest value, and layouts that do not match the buffer refused.
#include <gtest/gtest.h>

#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/render/raster_grid.hpp"

namespace actseq::render {
namespace {

// 2 frames x 2 layers of 8 x 8: column 0 unsigned, column 1 signed; cells 16 px (2 px per raster pixel).
RasterGridLayout two_by_two() {
  RasterGridLayout layout;
  layout.resolution_px = 8;
  layout.row_labels = {"t = -1 s", "t = 0 s"};
  layout.column_labels = {"indicator", "velocity"};
  layout.signed_columns = {false, true};
  layout.title = "test grid";
  return layout;
}

std::size_t at(std::size_t row, std::size_t column, int y, int x) {
  return (row * 2 + column) * 64 + static_cast<std::size_t>(y * 8 + x);
}

TEST(RasterGrid, EachLayerIsDrawnInItsCellWithItsColourMap) {
  const RasterGridLayout layout = two_by_two();
  const RasterGridStyle style{.cell_px = 16};
  std::vector<float> layers(4 * 64, 0.0F);
  layers[at(0, 0, 2, 3)] = 1.0F;   // frame 0, indicator: raster row 2, column 3
  layers[at(1, 0, 5, 1)] = 0.5F;   // frame 1, indicator: half grey
  layers[at(1, 1, 0, 0)] = -0.4F;  // frame 1, velocity: the most negative value -> full blue
  layers[at(1, 1, 7, 6)] = 0.4F;   // ... the most positive -> full vermillion
  layers[at(0, 1, 4, 4)] = 0.2F;   // half of the range -> half vermillion
  const Canvas canvas = draw_raster_grid(layers, layout, style);

  const auto pixel = [&](std::size_t row, std::size_t column, int y, int x) {
    const PixelPoint corner = raster_grid_cell_corner(layout, style, row, column);
    // The middle of the 2 x 2 image pixels of raster pixel (y, x).
    return canvas.pixel(static_cast<int>(corner.x) + 2 * x + 1, static_cast<int>(corner.y) + 2 * y + 1);
  };
  EXPECT_EQ(pixel(0, 0, 2, 3), palette::black);
  EXPECT_EQ(pixel(0, 0, 3, 2), palette::white);  // swapped row and column: empty
  EXPECT_EQ(pixel(1, 0, 2, 3), palette::white);  // the other frame: empty
  EXPECT_EQ(pixel(1, 0, 5, 1), (Colour{128, 128, 128}));
  EXPECT_EQ(pixel(1, 1, 0, 0), palette::blue);
  EXPECT_EQ(pixel(1, 1, 7, 6), palette::vermillion);
  const Colour half = pixel(0, 1, 4, 4);
  EXPECT_EQ(half, (Colour{234, 175, 128}));      // halfway from white to vermillion (213, 94, 0)
  EXPECT_EQ(pixel(0, 1, 0, 0), palette::white);  // zero velocity
  // Both image pixels of a raster pixel carry it (a 2x zoom, nearest neighbour).
  const PixelPoint corner = raster_grid_cell_corner(layout, style, 0, 0);
  EXPECT_EQ(canvas.pixel(static_cast<int>(corner.x) + 6, static_cast<int>(corner.y) + 4), palette::black);
  EXPECT_EQ(canvas.pixel(static_cast<int>(corner.x) + 8, static_cast<int>(corner.y) + 4), palette::white);
}

TEST(RasterGrid, CellsAreZoomedToAtLeast192PixelsByDefault) {
  RasterGridLayout layout = two_by_two();
  EXPECT_EQ(raster_grid_cell_px(layout), 192);  // 8 px x 24
  layout.resolution_px = 128;
  EXPECT_EQ(raster_grid_cell_px(layout), 256);  // x 2
  layout.resolution_px = 256;
  EXPECT_EQ(raster_grid_cell_px(layout), 256);  // x 1
}

TEST(RasterGrid, ABufferOrLayoutThatDoesNotMatchIsAConfigError) {
  const RasterGridLayout layout = two_by_two();
  std::vector<float> short_buffer(4 * 64 - 1);
  EXPECT_THROW(draw_raster_grid(short_buffer, layout), ConfigError);
  RasterGridLayout no_flags = layout;
  no_flags.signed_columns.pop_back();
  std::vector<float> layers(4 * 64);
  EXPECT_THROW(draw_raster_grid(layers, no_flags), ConfigError);
}

}  // namespace
}  // namespace actseq::render
