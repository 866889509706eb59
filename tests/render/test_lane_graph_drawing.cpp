#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "actseq/core/error.hpp"
#include "actseq/render/lane_graph_drawing.hpp"
#include "actseq/test/map_builders.hpp"
#include "render_test_helpers.hpp"

namespace actseq::render {

using geometry::Point;
using test::box;
using test::colour_at;
using test::has_colour_near;

// The 4-way intersection of map_builders.hpp, box |x|,|y| <= 10 m, arms 100 m long:
//
//                 N_in | N_out
//                  v   ^
//   W_out <----  +-------+  <---- E_in
//                |  box  |
//   W_in  ---->  +-------+  ----> E_out
//                  v   ^
//                S_out | S_in
class IntersectionPicture : public ::testing::Test {
 protected:
  map::LaneGraph graph = actseq::test::four_way_intersection(/*with_uturns=*/true);
  Canvas canvas = Canvas::at_resolution(graph.bounds(), 4.0);
  LaneGraphStyle style;

  Point middle_of(const char* lane_id) const {
    const map::Lane& lane = graph.lane(*graph.find(lane_id));
    return geometry::point_at(lane.centerline, lane.arc_length_m, 0.5 * lane.length_m());
  }
};

TEST_F(IntersectionPicture, CenterlinesAreColouredByTurnDirection) {
  EXPECT_EQ(draw_lane_graph(canvas, graph, style), graph.size());
  EXPECT_TRUE(has_colour_near(canvas, Point(-60, -1.75), style.straight));  // W_in, far from the box
  EXPECT_TRUE(has_colour_near(canvas, middle_of("W>S"), style.right_turn));
  EXPECT_TRUE(has_colour_near(canvas, middle_of("S>E"), style.right_turn));
  EXPECT_TRUE(has_colour_near(canvas, middle_of("N>W"), style.right_turn));
  EXPECT_TRUE(has_colour_near(canvas, middle_of("W>W"), style.uturn));
  EXPECT_TRUE(has_colour_near(canvas, middle_of("W>N"), style.left_turn));  // left turns cross only each other
}

TEST_F(IntersectionPicture, RoadSurfaceAndIntersectionShading) {
  style.draw_legend = false;
  style.draw_scale_bar = false;
  draw_lane_graph(canvas, graph, style);
  EXPECT_EQ(colour_at(canvas, Point(-60, -3.0)), style.road_surface);  // 1.25 m off W_in's centerline
  EXPECT_EQ(colour_at(canvas, Point(-60, -30)), canvas.background());  // between the arms: no road
  // Inside the box the surface is tinted orange (red well above blue), unlike the plain grey of the arms.
  const Colour tinted = colour_at(canvas, Point(-6, -3.0));
  EXPECT_GT(tinted.r - tinted.b, 40);
}

TEST_F(IntersectionPicture, DirectionArrowsSitOnTheLanes) {
  style.draw_road_surface = false;
  style.draw_legend = false;
  style.draw_scale_bar = false;
  LaneGraphStyle no_arrows = style;
  no_arrows.draw_arrows = false;
  Canvas plain = Canvas::at_resolution(graph.bounds(), 4.0);
  draw_lane_graph(canvas, graph, style);
  draw_lane_graph(plain, graph, no_arrows);
  cv::Mat difference;
  cv::absdiff(test::image_of(canvas), test::image_of(plain), difference);
  cv::Mat grey;
  cv::cvtColor(difference, grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey), 100);  // several arrows, each dozens of pixels
  // Arrow heads are wider than the 2 px centerline: 2 px beside W_in's centerline, only arrows leave marks.
  const map::Lane& w_in = graph.lane(*graph.find("W_in"));
  int off_line_arrow_pixels = 0;
  for (double x = w_in.bounds.min.x(); x < w_in.bounds.max.x(); x += 0.25)
    if (has_colour_near(canvas, Point(x, -1.75 + 0.5), style.straight, 0, 60)) ++off_line_arrow_pixels;
  EXPECT_GT(off_line_arrow_pixels, 0);
}

TEST_F(IntersectionPicture, LegendAndScaleBarCanBeSwitchedOff) {
  style.draw_legend = false;
  style.draw_scale_bar = false;
  draw_lane_graph(canvas, graph, style);
  EXPECT_EQ(canvas.pixel(20, 20), canvas.background());
  EXPECT_EQ(canvas.pixel(20, canvas.height_px() - 20), canvas.background());
  Canvas with_legend = Canvas::at_resolution(graph.bounds(), 4.0);
  draw_lane_graph(with_legend, graph, LaneGraphStyle{});
  EXPECT_NE(with_legend.pixel(20, 20), with_legend.background());
  EXPECT_NE(with_legend.pixel(20, with_legend.height_px() - 20), with_legend.background());
}

TEST_F(IntersectionPicture, LegendMovesToACornerWithoutRoads) {
  // Crop so that the west arm runs through the top-left corner: the legend must avoid it.
  const geometry::BoundingBox crop = box(-100, -60, 60, 10);  // roads: along the top, and down at x = 0
  Canvas with_road_top_left = Canvas::at_resolution(crop, 4.0);
  style.draw_scale_bar = false;
  style.draw_road_surface = false;
  draw_lane_graph(with_road_top_left, graph, style);
  LaneGraphStyle lanes_only = style;
  lanes_only.draw_legend = false;
  Canvas reference = Canvas::at_resolution(crop, 4.0);
  draw_lane_graph(reference, graph, lanes_only);
  // Every lane pixel of the reference is still there: the legend covered no lane.
  cv::Mat background_pixels;
  cv::inRange(test::image_of(reference), test::bgr(reference.background()), test::bgr(reference.background()),
              background_pixels);
  cv::Mat changed;
  cv::absdiff(test::image_of(reference), test::image_of(with_road_top_left), changed);
  cv::Mat changed_grey;
  cv::cvtColor(changed, changed_grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(changed_grey), 1000);                    // a legend was drawn
  EXPECT_EQ(cv::countNonZero(changed_grey & ~background_pixels), 0);  // but not over a lane
}

TEST_F(IntersectionPicture, LanesOutsideTheCanvasAreSkipped) {
  style.draw_legend = false;
  style.draw_scale_bar = false;
  Canvas far_away = Canvas::at_resolution(box(500, 500, 600, 600), 2.0);
  EXPECT_EQ(draw_lane_graph(far_away, graph, style), 0u);
  cv::Mat grey;
  cv::cvtColor(test::image_of(far_away), grey, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(grey != grey.at<std::uint8_t>(0, 0)), 0);
  // Zoomed into the west arm: only W_in and W_out are near.
  Canvas west_arm = Canvas::at_resolution(box(-100, -5, -50, 5), 4.0);
  EXPECT_EQ(draw_lane_graph(west_arm, graph, style), 2u);
}

TEST_F(IntersectionPicture, ZoomedOutCityScaleStillShowsLanes) {
  Canvas small = Canvas::fitting(graph.bounds(), 120);  // under 1 px per metre
  style.draw_scale_bar = false;
  draw_lane_graph(small, graph, style);
  EXPECT_EQ(small.pixel(20, 20), small.background());  // no legend on a thumbnail: it would cover the map
  EXPECT_TRUE(has_colour_near(small, Point(-60, -1.75), style.straight, 1, 90));
}

TEST(LaneGraphStyle, RejectsNonsense) {
  LaneGraphStyle style;
  style.intersection_opacity = 2.0;
  EXPECT_THROW(style.validate(), ConfigError);
  style = LaneGraphStyle{};
  style.arrow_spacing_px = 0;
  EXPECT_THROW(style.validate(), ConfigError);
  style = LaneGraphStyle{};
  style.centerline_px = 0;
  EXPECT_THROW(style.validate(), ConfigError);
}

}  // namespace actseq::render
