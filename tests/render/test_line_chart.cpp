// Line charts: one panel per chart, series drawn in their colours, the legend in the emptier right corner, bad
// series refused.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "actseq/core/error.hpp"
#include "actseq/render/line_chart.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::render {
namespace {

// Pixels close to the Okabe-Ito blue (BGR 178, 114, 0) of the first series.
int blue_pixels(const cv::Mat& image, cv::Rect box) {
  int count = 0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    for (int x = box.x; x < box.x + box.width; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - 178) < 20 && std::abs(p[1] - 114) < 20 && p[2] < 30) ++count;
    }
  }
  return count;
}

TEST(LineChart, OnePanelPerChartAndTheLineWhereTheDataIs) {
  test::ScratchDir dir("line_chart");
  // Rising from bottom left to top right: the line crosses the top right, the legend goes bottom right.
  LineChart rising{"rising", "epoch", "mAP", {{"val", {1, 2, 3, 4}, {0.1, 0.2, 0.3, 0.4}}}};
  LineChart empty{"empty", "epoch", "loss", {}};
  save_line_charts_png({rising, empty}, dir / "chart.png");
  const cv::Mat image = cv::imread((dir / "chart.png").string());
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 2 * 640);
  EXPECT_EQ(image.rows, 420);
  // Plot area of the first panel: x 70..620, y 40..365. The line runs bottom left -> top right.
  EXPECT_GT(blue_pixels(image, cv::Rect(75, 300, 60, 60)), 20);   // bottom left: the line starts here
  EXPECT_GT(blue_pixels(image, cv::Rect(560, 40, 60, 60)), 20);   // top right: it ends here
  EXPECT_EQ(blue_pixels(image, cv::Rect(75, 40, 100, 80)), 0);    // top left: nothing
  EXPECT_GT(blue_pixels(image, cv::Rect(460, 320, 40, 45)), 10);  // the legend's blue swatch, bottom right
  EXPECT_EQ(blue_pixels(image, cv::Rect(640, 0, 640, 420)), 0);   // the empty panel has no series
}

TEST(LineChart, ASeriesWithMoreXThanYIsRefusedAndNothingIsWritten) {
  test::ScratchDir dir("line_chart_bad");
  LineChart bad{"bad", "x", "y", {{"s", {1, 2, 3}, {1, 2}}}};
  EXPECT_THROW(save_line_charts_png({bad}, dir / "bad.png"), ConfigError);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.png"));
}

}  // namespace
}  // namespace actseq::render
