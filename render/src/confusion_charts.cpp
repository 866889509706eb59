// Confusion heat maps: the five actions (labeler against truth) and ordered sequences (predictions against truth).
#include <fmt/format.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "actseq/core/error.hpp"
#include "actseq/render/metric_charts.hpp"
#include "png_opencv.hpp"

namespace actseq::render {

void save_action_confusion_png(const ActionConfusionFigure& figure, const std::filesystem::path& path) {
  constexpr int cell = 110, margin_left = 90, margin_top = 80, margin_bottom = 50;
  const int n = static_cast<int>(data::action_count);
  cv::Mat image(margin_top + n * cell + margin_bottom, margin_left + n * cell + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto& norm = figure.row_shares;
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(image, figure.title, {10, 28}, font, 0.7, {0, 0, 0}, 2, cv::LINE_AA);
  cv::putText(image, "predicted", {margin_left + n * cell / 2 - 45, 58}, font, 0.55, {60, 60, 60}, 1, cv::LINE_AA);
  for (int i = 0; i < n; ++i) {
    const auto code = std::string(data::to_code(data::all_actions[static_cast<std::size_t>(i)]));
    cv::putText(image, code, {margin_left + i * cell + cell / 2 - 10, margin_top - 6}, font, 0.6, {0, 0, 0}, 1,
                cv::LINE_AA);
    cv::putText(image, code, {margin_left - 40, margin_top + i * cell + cell / 2 + 6}, font, 0.6, {0, 0, 0}, 1,
                cv::LINE_AA);
    for (int j = 0; j < n; ++j) {
      const double v = norm[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      const cv::Rect r(margin_left + j * cell, margin_top + i * cell, cell, cell);
      const int shade = static_cast<int>(255 * (1 - v));
      cv::rectangle(image, r, cv::Scalar(255, shade, shade), cv::FILLED);  // blue scale
      cv::rectangle(image, r, cv::Scalar(180, 180, 180), 1);
      const cv::Scalar ink = v > 0.55 ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0);
      cv::putText(image, fmt::format("{:.1f}%", 100 * v), {r.x + 18, r.y + cell / 2}, font, 0.55, ink, 1, cv::LINE_AA);
      const auto count = figure.counts[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      cv::putText(image, fmt::format("n={}", count), {r.x + 18, r.y + cell / 2 + 22}, font, 0.4, ink, 1, cv::LINE_AA);
    }
  }
  cv::putText(image, "truth (rows sum to 100%)", {10, margin_top + n * cell + 35}, font, 0.5, {60, 60, 60}, 1,
              cv::LINE_AA);
  png::save_mat(image, path);
}

void save_sequence_confusion_png(const SequenceConfusionFigure& figure, const std::filesystem::path& path) {
  const std::size_t m = figure.labels.size();
  const bool square =
      figure.row_shares.size() == m && std::all_of(figure.row_shares.begin(), figure.row_shares.end(),
                                                   [m](const std::vector<double>& row) { return row.size() == m; });
  if (!square)
    throw InternalError(
        fmt::format("confusion figure \"{}\": {} labels but the shares are not {} x {}", figure.title, m, m, m));
  const auto& names = figure.labels;
  const int cell = 62, left = 90, top = 90, bottom = 50;
  const int side = static_cast<int>(m);
  cv::Mat image(top + side * cell + bottom, std::max(left + side * cell + 20, 520), CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(image, figure.title, {10, 28}, font, 0.65, {0, 0, 0}, 2, cv::LINE_AA);
  cv::putText(image, fmt::format("predicted (rows sum to {}%)", 100 * figure.ranks), {left, 58}, font, 0.5,
              {60, 60, 60}, 1, cv::LINE_AA);
  for (int i = 0; i < side; ++i) {
    const auto& name = names[static_cast<std::size_t>(i)];
    cv::putText(image, name, {left + i * cell + 6, top - 8}, font, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(image, name, {8, top + i * cell + cell / 2 + 5}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    for (int j = 0; j < side; ++j) {
      const double v = figure.row_shares[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      const cv::Rect r(left + j * cell, top + i * cell, cell, cell);
      const int shade = static_cast<int>(255 * (1 - std::min(1.0, v)));
      cv::rectangle(image, r, cv::Scalar(255, shade, shade), cv::FILLED);
      cv::rectangle(image, r, cv::Scalar(180, 180, 180), 1);
      const cv::Scalar ink = v > 0.55 ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0);
      if (v > 0)  // a rare confusion reads "<1", not "0"
        cv::putText(image, v < 0.005 ? std::string("<1") : fmt::format("{:.0f}", 100 * v),
                    {r.x + 14, r.y + cell / 2 + 5}, font, 0.45, ink, 1, cv::LINE_AA);
    }
  }
  cv::putText(image, fmt::format("truth: sequences with >= {} samples", figure.min_truth_samples),
              {10, top + side * cell + 32}, font, 0.45, {60, 60, 60}, 1, cv::LINE_AA);
  png::save_mat(image, path);
}

}  // namespace actseq::render
