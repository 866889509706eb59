// Line charts (learning curves and the like) as PNG: panels side by side, each with axes, ticks and a legend.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace actseq::render {

struct ChartSeries {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;  // same size as x; non-finite points are skipped
};

struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<ChartSeries> series;  // coloured in the Okabe-Ito order
};

// One panel per chart, 640 x 420 px each, written atomically. A chart without points shows its axes and "no data".
// ConfigError when a series' x and y differ in size; ExternalError when OpenCV cannot encode.
void save_line_charts_png(const std::vector<LineChart>& charts, const std::filesystem::path& path);

}  // namespace actseq::render
