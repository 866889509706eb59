// Evaluation figures read back from their PNGs: PR curves drawn as steps and reliability dots in the action colours
// (the palette of every other picture), confusion cells shaded by their share, mismatched inputs refused.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "actseq/core/error.hpp"
#include "actseq/render/action_colours.hpp"
#include "actseq/render/metric_charts.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::render {
namespace {

using data::Action;

// The unit-square plots' axes: x 70..520 px, y 50..540 px (y grows down), in a 720 x 600 px image.
cv::Point unit_pixel(double x, double y) {
  return {70 + static_cast<int>(std::lround(450 * x)), 50 + static_cast<int>(std::lround(490 * (1 - y)))};
}

int distance(const cv::Vec3b& pixel, Colour c) {
  return std::abs(pixel[0] - c.b) + std::abs(pixel[1] - c.g) + std::abs(pixel[2] - c.r);
}

cv::Vec3b at(const cv::Mat& image, cv::Point p) { return image.at<cv::Vec3b>(p.y, p.x); }

cv::Mat read_png(const std::filesystem::path& path) {
  cv::Mat image = cv::imread(path.string());
  EXPECT_FALSE(image.empty()) << path;
  return image;
}

TEST(MetricCharts, PrecisionRecallCurvesAreStepsInTheActionColour) {
  const test::ScratchDir dir("metric_charts_pr");
  // Operating points (recall 0.5, precision 0.8) then (1.0, 0.4): precision holds at 0.8 until recall 0.5, then 0.4.
  save_precision_recall_png({{Action::cruise, "c  AP 60.0", {0.5, 1.0}, {0.8, 0.4}}}, "PR", dir / "pr.png");
  const cv::Mat image = read_png(dir / "pr.png");
  ASSERT_EQ(image.cols, 720);
  ASSERT_EQ(image.rows, 600);
  const Colour cruise = action_colour(Action::cruise);
  EXPECT_LT(distance(at(image, unit_pixel(0.25, 0.8)), cruise), 40);   // the first step
  EXPECT_LT(distance(at(image, unit_pixel(0.5, 0.6)), cruise), 40);    // the drop at recall 0.5
  EXPECT_LT(distance(at(image, unit_pixel(0.75, 0.4)), cruise), 40);   // the second step
  EXPECT_GT(distance(at(image, unit_pixel(0.75, 0.6)), cruise), 200);  // no straight line between the points
  EXPECT_GT(distance(at(image, unit_pixel(0.75, 0.8)), cruise), 200);
  EXPECT_LT(distance(at(image, {546, 56}), cruise), 40);  // the legend's swatch, right of the axes
}

TEST(MetricCharts, ReliabilityDotsPerBinAndTheDashedDiagonal) {
  const test::ScratchDir dir("metric_charts_reliability");
  save_reliability_png(
      {{Action::turn_left, "tl  ECE 0.100", {0.2, 0.8}, {0.3, 0.7}}, {Action::change_right, "lr  ECE 0.000", {}, {}}},
      "Reliability", dir / "rel.png");
  const cv::Mat image = read_png(dir / "rel.png");
  const Colour turn_left = action_colour(Action::turn_left);
  for (const cv::Point dot : {unit_pixel(0.2, 0.3), unit_pixel(0.8, 0.7)})
    for (const cv::Point offset : {cv::Point(0, 0), cv::Point(2, 0), cv::Point(0, -2)})  // a dot, not just the line
      EXPECT_LT(distance(at(image, dot + offset), turn_left), 40);
  EXPECT_GT(distance(at(image, unit_pixel(0.025, 0.025)), palette::white), 150);  // a grey dash of y = x
  EXPECT_LT(distance(at(image, unit_pixel(0.075, 0.075)), palette::white), 30);   // the gap after it
  // A class without bins still gets its legend line, in its own colour, one row below.
  EXPECT_LT(distance(at(image, {546, 80}), action_colour(Action::change_right)), 40);
}

TEST(MetricCharts, CurvesWithMoreXThanYAreRefusedAndNothingIsWritten) {
  const test::ScratchDir dir("metric_charts_bad");
  const std::vector<ActionCurve> bad = {{Action::cruise, "c", {0.1, 0.2}, {0.5}}};
  EXPECT_THROW(save_precision_recall_png(bad, "PR", dir / "pr.png"), InternalError);
  EXPECT_THROW(save_reliability_png(bad, "Reliability", dir / "rel.png"), InternalError);
  EXPECT_FALSE(std::filesystem::exists(dir / "pr.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "rel.png"));
}

TEST(MetricCharts, ActionConfusionCellsAreShadedByTheirRowShare) {
  const test::ScratchDir dir("metric_charts_confusion");
  ActionConfusionFigure figure{"labeler vs truth", {}, {}};
  figure.counts[1] = {1, 1, 0, 0, 0};
  figure.row_shares[1] = {0.5, 0.5, 0, 0, 0};
  figure.counts[2][2] = 7;
  figure.row_shares[2][2] = 1.0;
  save_action_confusion_png(figure, dir / "cm.png");
  const cv::Mat image = read_png(dir / "cm.png");
  ASSERT_EQ(image.cols, 90 + 5 * 110 + 20);
  ASSERT_EQ(image.rows, 80 + 5 * 110 + 50);
  // The top-left corner of cell (row i, column j), inside its grey border and away from its text.
  const auto cell = [&](int i, int j) { return at(image, {90 + j * 110 + 5, 80 + i * 110 + 5}); };
  EXPECT_EQ(cell(2, 2), cv::Vec3b(255, 0, 0));      // 100 %: full blue
  EXPECT_EQ(cell(1, 0), cv::Vec3b(255, 127, 127));  // 50 %
  EXPECT_EQ(cell(0, 0), cv::Vec3b(255, 255, 255));  // an empty row stays white
}

TEST(MetricCharts, SequenceConfusionIsAtLeast520PxWideAndRefusesRaggedShares) {
  const test::ScratchDir dir("metric_charts_sequences");
  SequenceConfusionFigure figure{"Top-2", {"c", "c,ll", "other"}, {{1.0, 1.0, 0}, {0, 2.0, 0}, {0.25, 0, 0}}, 2, 10};
  save_sequence_confusion_png(figure, dir / "cm.png");
  const cv::Mat image = read_png(dir / "cm.png");
  ASSERT_EQ(image.cols, 520);
  ASSERT_EQ(image.rows, 90 + 3 * 62 + 50);
  const auto cell = [&](int i, int j) { return at(image, {90 + j * 62 + 3, 90 + i * 62 + 3}); };
  EXPECT_EQ(cell(1, 1), cv::Vec3b(255, 0, 0));  // a share above 1 (top-2) is as dark as 1
  EXPECT_EQ(cell(2, 0), cv::Vec3b(255, 191, 191));
  EXPECT_EQ(cell(1, 0), cv::Vec3b(255, 255, 255));

  figure.row_shares.pop_back();
  EXPECT_THROW(save_sequence_confusion_png(figure, dir / "ragged.png"), InternalError);
  EXPECT_FALSE(std::filesystem::exists(dir / "ragged.png"));
}

}  // namespace
}  // namespace actseq::render
