#include <gtest/gtest.h>

#include <array>

#include "actseq/core/error.hpp"
#include "actseq/render/draw.hpp"
#include "render_test_helpers.hpp"

namespace actseq::render {

using geometry::Point;
using test::box;
using test::colour_at;
using test::has_colour_near;

class DrawTest : public ::testing::Test {
 protected:
  Canvas canvas = Canvas::at_resolution(box(0, 0, 100, 50), 4.0);
  bool untouched(const Point& p) const { return colour_at(canvas, p) == palette::paper; }
};

TEST_F(DrawTest, PolylineCoversItsPointsAndNothingFarAway) {
  const std::array<Point, 3> line{Point(10, 25), Point(50, 25), Point(50, 45)};
  draw_polyline(canvas, line, palette::blue, 3);
  EXPECT_TRUE(has_colour_near(canvas, Point(30, 25), palette::blue));
  EXPECT_TRUE(has_colour_near(canvas, Point(50, 40), palette::blue));
  EXPECT_TRUE(untouched(Point(30, 28)));  // 3 m = 12 px off the line
  EXPECT_TRUE(untouched(Point(80, 25)));
}

TEST_F(DrawTest, StrokeWidthInMetresScalesWithResolution) {
  const std::array<Point, 2> line{Point(10, 25), Point(90, 25)};
  draw_polyline_m(canvas, line, palette::mid_grey, 4.0);  // 16 px wide
  EXPECT_EQ(colour_at(canvas, Point(50, 26.5)), palette::mid_grey);
  EXPECT_EQ(colour_at(canvas, Point(50, 23.5)), palette::mid_grey);
  EXPECT_TRUE(untouched(Point(50, 28)));
}

TEST_F(DrawTest, PointsAreDiscs) {
  const std::array<Point, 2> points{Point(20, 20), Point(70, 30)};
  draw_points(canvas, points, palette::vermillion, 4.0);
  EXPECT_EQ(colour_at(canvas, Point(20, 20)), palette::vermillion);
  EXPECT_EQ(colour_at(canvas, Point(70, 30)), palette::vermillion);
  EXPECT_TRUE(untouched(Point(45, 25)));
}

TEST_F(DrawTest, ArrowHeadPointsAlongItsHeading) {
  // Heading +y (north): the filled triangle lies south of the tip, nothing north of it.
  draw_arrow_head(canvas, Point(50, 25), M_PI / 2, palette::black, 20.0);
  EXPECT_TRUE(has_colour_near(canvas, Point(50, 22), palette::black));  // 12 px behind the tip
  EXPECT_TRUE(untouched(Point(50, 27)));
  EXPECT_TRUE(untouched(Point(47, 27)));
}

TEST_F(DrawTest, ArrowHasShaftAndHead) {
  draw_arrow(canvas, Point(10, 10), Point(40, 10), palette::bluish_green, 2, 12.0);
  EXPECT_TRUE(has_colour_near(canvas, Point(20, 10), palette::bluish_green));
  EXPECT_TRUE(has_colour_near(canvas, Point(39, 10.5), palette::bluish_green, 1, 60));  // the head widens
  EXPECT_TRUE(untouched(Point(45, 10)));
}

TEST_F(DrawTest, TextMarksPixelsAroundItsAnchor) {
  TextStyle style;
  style.colour = palette::black;
  style.height_px = 14;
  draw_text(canvas, Point(20, 20), "lane 42", style);
  int dark = 0;
  const PixelPoint anchor = canvas.to_pixel(Point(20, 20));
  for (int row = static_cast<int>(anchor.y) - 14; row <= static_cast<int>(anchor.y); ++row)
    for (int column = static_cast<int>(anchor.x); column < static_cast<int>(anchor.x) + 60; ++column)
      if (test::colour_distance(canvas.pixel(column, row), palette::black) < 300) ++dark;  // clearly darker
  EXPECT_GT(dark, 40);
  EXPECT_TRUE(untouched(Point(80, 40)));
}

TEST_F(DrawTest, TranslucentLayerBlendsOnceEvenWhereStrokesOverlap) {
  canvas.fill(palette::white);
  const std::array<Point, 2> line{Point(10, 25), Point(90, 25)};
  draw_translucent(canvas, 0.5, [&](Canvas& layer) {
    draw_polyline_m(layer, line, palette::black, 4.0);
    draw_polyline_m(layer, line, palette::black, 4.0);  // overlap: still half-way grey, not darker
  });
  const Colour c = colour_at(canvas, Point(50, 25));
  EXPECT_NEAR(c.r, 128, 2);
  EXPECT_NEAR(c.g, 128, 2);
  EXPECT_EQ(colour_at(canvas, Point(50, 40)), palette::white);
  EXPECT_THROW(draw_translucent(canvas, 1.5, [](Canvas&) {}), ConfigError);
}

TEST_F(DrawTest, LegendIsAPanelInTheChosenCorner) {
  draw_legend(canvas, {{"left turn", palette::blue, LegendSymbol::line}}, "", Corner::top_right);
  EXPECT_EQ(canvas.pixel(3, 3), palette::paper);  // top-left untouched
  bool found_blue = false;
  for (int row = 0; row < 60; ++row)
    for (int column = canvas.width_px() - 150; column < canvas.width_px(); ++column)
      found_blue = found_blue || test::colour_distance(canvas.pixel(column, row), palette::blue) < 30;
  EXPECT_TRUE(found_blue);
}

TEST_F(DrawTest, ScaleBarSitsBottomLeft) {
  draw_scale_bar(canvas);
  bool found_black = false;
  for (int row = canvas.height_px() - 40; row < canvas.height_px(); ++row)
    for (int column = 0; column < 120; ++column)
      found_black = found_black || canvas.pixel(column, row) == palette::black;
  EXPECT_TRUE(found_black);
  EXPECT_TRUE(untouched(Point(90, 45)));
}

}  // namespace actseq::render
