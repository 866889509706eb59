// Line plots on the unit square: precision-recall curves and reliability diagrams, one curve per action.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string_view>

#include "actseq/core/error.hpp"
#include "actseq/render/action_colours.hpp"
#include "actseq/render/metric_charts.hpp"
#include "opencv_view.hpp"
#include "png_opencv.hpp"

namespace actseq::render {

namespace {

constexpr int kWidth = 720, kHeight = 600;
constexpr int kLeft = 70, kRight = 200, kTop = 50, kBottom = 60;  // the legend sits right of the axes
const cv::Scalar kInk(0, 0, 0), kGrid(225, 225, 225), kMuted(110, 110, 110);
constexpr auto kFont = cv::FONT_HERSHEY_SIMPLEX;

struct Series {
  std::string label;                // legend text
  cv::Scalar colour;                // BGR
  std::vector<cv::Point2d> points;  // in [0, 1] x [0, 1]
  bool markers = false;             // a dot at every point (few points: reliability bins)
};

struct UnitSquarePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool diagonal = false;  // the dashed y = x of perfect calibration
  std::vector<Series> series;
};

cv::Point to_pixel(const cv::Point2d& p) {
  const double w = kWidth - kLeft - kRight, h = kHeight - kTop - kBottom;
  const double x = std::clamp(p.x, 0.0, 1.0), y = std::clamp(p.y, 0.0, 1.0);
  return {kLeft + static_cast<int>(std::lround(x * w)), kTop + static_cast<int>(std::lround((1 - y) * h))};
}

void text(cv::Mat& image, std::string_view s, cv::Point at, double scale, const cv::Scalar& colour, int thickness = 1) {
  cv::putText(image, std::string(s), at, kFont, scale, colour, thickness, cv::LINE_AA);
}

cv::Mat draw(const UnitSquarePlot& plot) {
  cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  text(image, plot.title, {kLeft, 30}, 0.65, kInk, 2);
  for (int i = 0; i <= 10; ++i) {  // grid and ticks every 0.1
    const double v = i / 10.0;
    cv::line(image, to_pixel({v, 0}), to_pixel({v, 1}), kGrid, 1);
    cv::line(image, to_pixel({0, v}), to_pixel({1, v}), kGrid, 1);
    if (i % 2 == 0) {
      const std::string label = fmt::format("{:.1f}", v);
      text(image, label, to_pixel({v, 0}) + cv::Point(-12, 20), 0.42, kMuted);
      text(image, label, to_pixel({0, v}) + cv::Point(-34, 5), 0.42, kMuted);
    }
  }
  cv::rectangle(image, to_pixel({0, 1}), to_pixel({1, 0}), kInk, 1);
  text(image, plot.x_label, {kLeft + (kWidth - kLeft - kRight) / 2 - 40, kHeight - 15}, 0.5, kInk);
  // The y label reads bottom to top: drawn on its own strip, then rotated into place.
  cv::Mat strip(24, kHeight - kTop - kBottom, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(strip, plot.y_label, {strip.cols / 2 - 40, 17}, kFont, 0.5, kInk, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  rotated.copyTo(image(cv::Rect(4, kTop, rotated.cols, rotated.rows)));
  if (plot.diagonal) {
    for (int i = 0; i < 20; i += 2)
      cv::line(image, to_pixel({i / 20.0, i / 20.0}), to_pixel({(i + 1) / 20.0, (i + 1) / 20.0}), kMuted, 1,
               cv::LINE_AA);
  }
  int legend_y = kTop + 10;
  for (const Series& s : plot.series) {
    std::vector<cv::Point> pixels;
    pixels.reserve(s.points.size());
    for (const cv::Point2d& p : s.points) pixels.push_back(to_pixel(p));
    if (pixels.size() >= 2) cv::polylines(image, pixels, false, s.colour, 2, cv::LINE_AA);
    if (s.markers)
      for (const cv::Point& p : pixels) cv::circle(image, p, 4, s.colour, cv::FILLED, cv::LINE_AA);
    const int x = kWidth - kRight + 15;
    cv::line(image, {x, legend_y - 4}, {x + 22, legend_y - 4}, s.colour, 3, cv::LINE_AA);
    text(image, s.label, {x + 28, legend_y}, 0.45, kInk);
    legend_y += 24;
  }
  return image;
}

void check_sizes(const ActionCurve& curve, const std::string& title) {
  if (curve.x.size() != curve.y.size()) {
    throw InternalError(fmt::format("chart \"{}\": curve \"{}\" has {} x values and {} y values", title, curve.legend,
                                    curve.x.size(), curve.y.size()));
  }
}

}  // namespace

void save_precision_recall_png(const std::vector<ActionCurve>& curves, const std::string& title,
                               const std::filesystem::path& path) {
  UnitSquarePlot figure{title, "recall", "precision", false, {}};
  for (const ActionCurve& curve : curves) {
    check_sizes(curve, title);
    Series series{curve.legend, detail::bgr(action_colour(curve.action)), {}, false};
    // Steps: precision holds until recall reaches the next point (the AP sum's rectangles).
    double previous_recall = 0;
    for (std::size_t i = 0; i < curve.x.size(); ++i) {
      series.points.emplace_back(previous_recall, curve.y[i]);
      series.points.emplace_back(curve.x[i], curve.y[i]);
      previous_recall = curve.x[i];
    }
    figure.series.push_back(std::move(series));
  }
  png::save_mat(draw(figure), path);
}

void save_reliability_png(const std::vector<ActionCurve>& curves, const std::string& title,
                          const std::filesystem::path& path) {
  UnitSquarePlot figure{title, "mean predicted probability", "observed share", true, {}};
  for (const ActionCurve& curve : curves) {
    check_sizes(curve, title);
    Series series{curve.legend, detail::bgr(action_colour(curve.action)), {}, true};
    for (std::size_t i = 0; i < curve.x.size(); ++i) series.points.emplace_back(curve.x[i], curve.y[i]);
    figure.series.push_back(std::move(series));
  }
  png::save_mat(draw(figure), path);
}

}  // namespace actseq::render
