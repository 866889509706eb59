#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/render/canvas.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "render_test_helpers.hpp"

namespace actseq::render {

using geometry::Point;
using test::box;

TEST(Canvas, WorldBoxMapsInsideMarginsWithYUp) {
  CanvasOptions options;
  options.margin_px = 10;
  const Canvas canvas = Canvas::at_resolution(box(0, 0, 100, 50), 2.0, options);
  EXPECT_EQ(canvas.width_px(), 220);
  EXPECT_EQ(canvas.height_px(), 120);
  EXPECT_DOUBLE_EQ(canvas.metres_per_pixel(), 0.5);
  // World top-left corner (0, 50) is at the image's top-left inside the margin; y = 0 is near the bottom.
  EXPECT_NEAR(canvas.to_pixel(Point(0, 50)).x, 10.0, 1e-9);
  EXPECT_NEAR(canvas.to_pixel(Point(0, 50)).y, 10.0, 1e-9);
  EXPECT_NEAR(canvas.to_pixel(Point(100, 0)).x, 210.0, 1e-9);
  EXPECT_NEAR(canvas.to_pixel(Point(100, 0)).y, 110.0, 1e-9);
  const Point back = canvas.to_world(canvas.to_pixel(Point(37.5, 12.25)));
  EXPECT_NEAR(back.x(), 37.5, 1e-9);
  EXPECT_NEAR(back.y(), 12.25, 1e-9);
  const geometry::BoundingBox visible = canvas.visible_world();
  EXPECT_NEAR(visible.min.x(), -5.0, 1e-9);
  EXPECT_NEAR(visible.max.y(), 55.0, 1e-9);
}

TEST(Canvas, StartsWithTheBackgroundColour) {
  CanvasOptions options;
  options.background = palette::sky_blue;
  const Canvas canvas = Canvas::at_resolution(box(0, 0, 10, 10), 1.0, options);
  EXPECT_EQ(canvas.pixel(0, 0), palette::sky_blue);
  EXPECT_EQ(canvas.pixel(canvas.width_px() - 1, canvas.height_px() - 1), palette::sky_blue);
}

TEST(Canvas, FittingUsesTheLongestSide) {
  const Canvas wide = Canvas::fitting(box(1000, 2000, 2000, 2500), 2000);
  EXPECT_EQ(wide.width_px(), 2000);
  EXPECT_EQ(wide.height_px(), 2 * 24 + 976);  // 500 m at (2000 - 48) / 1000 px per metre
  const Canvas tall = Canvas::fitting(box(0, 0, 10, 400), 800);
  EXPECT_EQ(tall.height_px(), 800);
  EXPECT_LT(tall.width_px(), 100);
}

TEST(Canvas, FittingADegenerateBoxStillWorks) {
  const Canvas point = Canvas::fitting(box(5, 5, 5, 5), 300);
  EXPECT_GT(point.width_px(), 0);
  EXPECT_NEAR(point.to_pixel(Point(5, 5)).x, 24.0, 1e-6);
}

TEST(Canvas, RefusesBadRequests) {
  EXPECT_THROW(Canvas::at_resolution(geometry::BoundingBox{}, 1.0), ConfigError);
  EXPECT_THROW(Canvas::at_resolution(box(0, 0, 10, 10), 0.0), ConfigError);
  EXPECT_THROW(Canvas::at_resolution(box(0, 0, 10, 10), std::nan("")), ConfigError);
  EXPECT_THROW(Canvas::at_resolution(box(0, 0, 100000, 10), 10.0), ConfigError);  // a million pixels wide
  EXPECT_THROW(Canvas::fitting(box(0, 0, 10, 10), 40), ConfigError);              // nothing left inside margins
  CanvasOptions negative_margin;
  negative_margin.margin_px = -1;
  EXPECT_THROW(Canvas::at_resolution(box(0, 0, 10, 10), 1.0, negative_margin), ConfigError);
}

TEST(Canvas, CloneIsADeepCopy) {
  Canvas canvas = Canvas::at_resolution(box(0, 0, 10, 10), 1.0);
  Canvas copy = canvas.clone();
  copy.fill(palette::black);
  EXPECT_EQ(canvas.pixel(3, 3), palette::paper);
  EXPECT_EQ(copy.pixel(3, 3), palette::black);
}

TEST(Canvas, SavesPngAtomicallyAndItReadsBack) {
  namespace fs = std::filesystem;
  const actseq::test::ScratchDir dir("render");
  Canvas canvas = Canvas::at_resolution(box(0, 0, 30, 20), 2.0);
  canvas.set_pixel(7, 5, Colour{30, 20, 10});  // column 7, row 5; read back below as BGR

  const std::vector<std::uint8_t> bytes = encode_png(canvas);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes[1], 'P');
  EXPECT_EQ(bytes[2], 'N');
  EXPECT_EQ(bytes[3], 'G');

  const fs::path path = dir / "picture.png";
  save_png(canvas, path);
  const cv::Mat back = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, canvas.width_px());
  EXPECT_EQ(back.rows, canvas.height_px());
  EXPECT_EQ(back.at<cv::Vec3b>(5, 7), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);  // no temp file left
}

TEST(Canvas, SavingIntoAnUnwritablePlaceIsIoError) {
  const Canvas canvas = Canvas::at_resolution(box(0, 0, 10, 10), 1.0);
  EXPECT_THROW(save_png(canvas, "/proc/actseq_cannot_write_here/x.png"), IoError);
}

}  // namespace actseq::render
