#include "actseq/eval/report.hpp"

#include <fmt/format.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/png_opencv.hpp"

namespace actseq::eval {

void write_confusion_csv(const ConfusionMatrix& matrix, const std::filesystem::path& path) {
  std::string out = "truth\\predicted";
  for (Action p : data::all_actions) out += fmt::format(",{}", data::to_code(p));
  out += '\n';
  for (Action t : data::all_actions) {
    out += data::to_code(t);
    for (Action p : data::all_actions) out += fmt::format(",{}", matrix.at(t, p));
    out += '\n';
  }
  write_file_atomically(path, out);
}

void write_confusion_png(const ConfusionMatrix& matrix, const std::filesystem::path& path, const std::string& title) {
  constexpr int cell = 110, margin_left = 90, margin_top = 80, margin_bottom = 50;
  const int n = static_cast<int>(action_count);
  cv::Mat image(margin_top + n * cell + margin_bottom, margin_left + n * cell + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto norm = matrix.row_normalised();
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(image, title, {10, 28}, font, 0.7, {0, 0, 0}, 2, cv::LINE_AA);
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
      const auto count =
          matrix.at(data::all_actions[static_cast<std::size_t>(i)], data::all_actions[static_cast<std::size_t>(j)]);
      cv::putText(image, fmt::format("n={}", count), {r.x + 18, r.y + cell / 2 + 22}, font, 0.4, ink, 1, cv::LINE_AA);
    }
  }
  cv::putText(image, "truth (rows sum to 100%)", {10, margin_top + n * cell + 35}, font, 0.5, {60, 60, 60}, 1,
              cv::LINE_AA);
  png::save_mat(image, path);
}

std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string out = "|";
  for (const auto& h : header) out += " " + h + " |";
  out += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) out += " --- |";
  out += "\n";
  for (const auto& row : rows) {
    out += "|";
    for (const auto& c : row) out += " " + c + " |";
    out += "\n";
  }
  return out;
}

}  // namespace actseq::eval
