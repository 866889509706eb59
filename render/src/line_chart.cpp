#include "actseq/render/line_chart.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "actseq/core/error.hpp"
#include "actseq/render/canvas.hpp"
#include "opencv_view.hpp"
#include "png_opencv.hpp"

namespace actseq::render {

namespace {

constexpr int kPanelWidth = 640;
constexpr int kPanelHeight = 420;
constexpr int kLeft = 70;  // room for the y tick labels and axis label
constexpr int kRight = 20;
constexpr int kTop = 40;
constexpr int kBottom = 55;
const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kGrid(225, 225, 225);

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return lo > hi; }
  // Widened so a flat series still spans some height, with a 5 % margin.
  void pad() {
    if (empty()) {
      lo = 0;
      hi = 1;
    }
    if (hi - lo < 1e-9) {
      lo -= 0.5;
      hi += 0.5;
    }
    const double margin = 0.05 * (hi - lo);
    lo -= margin;
    hi += margin;
  }
};

// About five "nice" tick values (1, 2, 5 x 10^k steps) inside the range.
std::vector<double> ticks(const Range& r) {
  const double raw = (r.hi - r.lo) / 5;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  }
  std::vector<double> values;
  for (double v = std::ceil(r.lo / step) * step; v <= r.hi + 1e-12; v += step) values.push_back(v);
  return values;
}

void put_text(cv::Mat& image, const std::string& text, cv::Point at, double scale = 0.45, int thickness = 1) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, kInk, thickness, cv::LINE_AA);
}

void draw_panel(cv::Mat panel, const LineChart& chart) {
  Range xs;
  Range ys;
  for (const ChartSeries& s : chart.series) {
    if (s.x.size() != s.y.size()) {
      throw ConfigError(fmt::format("line chart \"{}\": series \"{}\" has {} x values and {} y values", chart.title,
                                    s.name, s.x.size(), s.y.size()));
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        xs.add(s.x[i]);
        ys.add(s.y[i]);
      }
    }
  }
  const bool has_data = !xs.empty();
  xs.pad();
  ys.pad();
  const int plot_w = kPanelWidth - kLeft - kRight;
  const int plot_h = kPanelHeight - kTop - kBottom;
  auto to_px = [&](double x, double y) {
    return cv::Point2d(kLeft + (x - xs.lo) / (xs.hi - xs.lo) * plot_w, kTop + (ys.hi - y) / (ys.hi - ys.lo) * plot_h);
  };
  for (double t : ticks(ys)) {
    const cv::Point2d p = to_px(xs.lo, t);
    cv::line(panel, {kLeft, static_cast<int>(p.y)}, {kLeft + plot_w, static_cast<int>(p.y)}, kGrid, 1);
    put_text(panel, fmt::format("{:.3g}", t), {4, static_cast<int>(p.y) + 4}, 0.4);
  }
  for (double t : ticks(xs)) {
    const cv::Point2d p = to_px(t, ys.lo);
    cv::line(panel, {static_cast<int>(p.x), kTop}, {static_cast<int>(p.x), kTop + plot_h}, kGrid, 1);
    put_text(panel, fmt::format("{:.3g}", t), {static_cast<int>(p.x) - 8, kTop + plot_h + 18}, 0.4);
  }
  cv::rectangle(panel, {kLeft, kTop}, {kLeft + plot_w, kTop + plot_h}, kInk, 1);
  put_text(panel, chart.title, {kLeft, 25}, 0.55, 1);
  put_text(panel, chart.x_label, {kLeft + plot_w / 2 - 20, kPanelHeight - 12});
  put_text(panel, chart.y_label, {4, kTop - 8}, 0.4);
  if (!has_data) put_text(panel, "no data", {kLeft + plot_w / 2 - 30, kTop + plot_h / 2}, 0.6);

  // The legend goes in the top or bottom right corner, whichever fewer points fall into.
  std::size_t top_right = 0;
  std::size_t bottom_right = 0;
  for (const ChartSeries& s : chart.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      const cv::Point2d p = to_px(s.x[i], s.y[i]);
      if (p.x < kLeft + plot_w - 160) continue;
      (p.y < kTop + plot_h / 2.0 ? top_right : bottom_right) += 1;
    }
  }
  const int legend_top =
      bottom_right < top_right ? kTop + plot_h - 10 - 18 * static_cast<int>(chart.series.size()) : kTop;
  const std::vector<Colour> colours = {palette::blue,   palette::vermillion,     palette::bluish_green,
                                       palette::orange, palette::reddish_purple, palette::sky_blue};
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    const ChartSeries& s = chart.series[k];
    const cv::Scalar colour = detail::bgr(colours[k % colours.size()]);
    std::vector<cv::Point> points;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      const cv::Point2d p = to_px(s.x[i], s.y[i]);
      points.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    }
    if (points.size() >= 2) cv::polylines(panel, points, false, colour, 2, cv::LINE_AA);
    for (const cv::Point& p : points) cv::circle(panel, p, 3, colour, cv::FILLED, cv::LINE_AA);
    // Legend, top right inside the plot.
    const int y = legend_top + 18 + static_cast<int>(k) * 18;
    cv::line(panel, {kLeft + plot_w - 150, y - 4}, {kLeft + plot_w - 128, y - 4}, colour, 2, cv::LINE_AA);
    put_text(panel, s.name, {kLeft + plot_w - 122, y}, 0.42);
  }
}

}  // namespace

void save_line_charts_png(const std::vector<LineChart>& charts, const std::filesystem::path& path) {
  const int panels = std::max<int>(1, static_cast<int>(charts.size()));
  cv::Mat image(kPanelHeight, kPanelWidth * panels, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int i = 0; i < static_cast<int>(charts.size()); ++i) {
    draw_panel(image(cv::Rect(i * kPanelWidth, 0, kPanelWidth, kPanelHeight)), charts[static_cast<std::size_t>(i)]);
  }
  png::save_mat(image, path);
}

}  // namespace actseq::render
