#include "actseq/eval/prediction_report.hpp"

#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/png_opencv.hpp"
#include "actseq/eval/report.hpp"
#include "plot.hpp"

namespace actseq::eval {

namespace {

std::string percent(std::optional<double> v) { return v ? fmt::format("{:.1f}", 100 * *v) : "-"; }

// Indices of `count` items evenly spread, first and last included (all of them when there are at most `limit`).
std::vector<std::size_t> thinned(std::size_t count, std::size_t limit) {
  std::vector<std::size_t> out;
  if (count <= limit) {
    for (std::size_t i = 0; i < count; ++i) out.push_back(i);
    return out;
  }
  for (std::size_t k = 0; k < limit; ++k) out.push_back(k * (count - 1) / (limit - 1));
  return out;
}

}  // namespace

void write_pr_curves(const StepMetrics& metrics, const std::filesystem::path& png, const std::filesystem::path& csv,
                     const std::string& title) {
  plot::UnitSquarePlot figure{title, "recall", "precision", false, {}};
  std::string out = "class,threshold,precision,recall\n";
  for (std::size_t c = 0; c < action_count; ++c) {
    const ClassScores& s = metrics.classes[c];
    const auto code = data::to_code(data::all_actions[c]);
    plot::Series series{fmt::format("{}  AP {}", code, percent(s.ap)), plot::class_colour(c), {}, false};
    // Steps in the drawn curve: precision holds until recall reaches the next point (the AP sum's rectangles).
    double previous_recall = 0;
    for (const PrCurvePoint& p : s.pr_curve) {
      series.points.emplace_back(previous_recall, p.precision);
      series.points.emplace_back(p.recall, p.precision);
      previous_recall = p.recall;
    }
    figure.series.push_back(std::move(series));
    for (const std::size_t i : thinned(s.pr_curve.size(), kMaxPrCsvPoints)) {
      const PrCurvePoint& p = s.pr_curve[i];
      out += fmt::format("{},{},{},{}\n", code, p.threshold, p.precision, p.recall);
    }
  }
  png::save_mat(plot::draw(figure), png);
  write_file_atomically(csv, out);
}

void write_reliability(const StepMetrics& metrics, const std::filesystem::path& png, const std::filesystem::path& csv,
                       const std::string& title) {
  plot::UnitSquarePlot figure{title, "mean predicted probability", "observed share", true, {}};
  std::string out = "class,bin_lower,bin_upper,count,mean_predicted,observed_share\n";
  for (std::size_t c = 0; c < action_count; ++c) {
    const ClassScores& s = metrics.classes[c];
    const auto code = data::to_code(data::all_actions[c]);
    plot::Series series{fmt::format("{}  ECE {:.3f}", code, s.ece), plot::class_colour(c), {}, true};
    for (const CalibrationBin& b : s.calibration) {
      out += fmt::format("{},{},{},{},{},{}\n", code, b.lower, b.upper, b.count, b.mean_predicted, b.observed_share);
      if (b.count > 0) series.points.emplace_back(b.mean_predicted, b.observed_share);
    }
    figure.series.push_back(std::move(series));
  }
  png::save_mat(plot::draw(figure), png);
  write_file_atomically(csv, out);
}

void write_sequence_confusion(const SequenceConfusion& matrix, const std::filesystem::path& png,
                              const std::filesystem::path& csv, const std::string& title, std::uint64_t min_count) {
  const std::size_t n = matrix.labels.size();
  std::string out = "truth\\predicted,samples";
  for (const std::string& label : matrix.labels) out += fmt::format(",\"{}\"", label);
  out += '\n';
  for (std::size_t i = 0; i < n; ++i) {
    out += fmt::format("\"{}\",{}", matrix.labels[i], matrix.truth_counts[i]);
    for (std::size_t j = 0; j < n; ++j) out += fmt::format(",{}", matrix.counts[i][j]);
    out += '\n';
  }
  write_file_atomically(csv, out);

  // Shown: labels with enough truth samples (labels are ordered by truth count), the rest folded into "other".
  std::size_t shown = 0;
  while (shown < n && matrix.truth_counts[shown] >= min_count) ++shown;
  const bool has_other = shown < n;
  const std::size_t m = shown + (has_other ? 1 : 0);
  const auto group = [&](std::size_t k) { return std::min(k, shown); };
  std::vector<std::vector<double>> cells(m, std::vector<double>(m, 0.0));
  std::vector<double> row_samples(m, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    row_samples[group(i)] += static_cast<double>(matrix.truth_counts[i]);
    for (std::size_t j = 0; j < n; ++j) cells[group(i)][group(j)] += static_cast<double>(matrix.counts[i][j]);
  }
  std::vector<std::string> names(matrix.labels.begin(), matrix.labels.begin() + static_cast<std::ptrdiff_t>(shown));
  if (has_other) names.emplace_back("other");

  const int cell = 62, left = 90, top = 90, bottom = 50;
  const int side = static_cast<int>(m);
  cv::Mat image(top + side * cell + bottom, std::max(left + side * cell + 20, 520), CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(image, title, {10, 28}, font, 0.65, {0, 0, 0}, 2, cv::LINE_AA);
  cv::putText(image, fmt::format("predicted (rows sum to {}%)", 100 * matrix.ranks), {left, 58}, font, 0.5,
              {60, 60, 60}, 1, cv::LINE_AA);
  for (int i = 0; i < side; ++i) {
    const auto& name = names[static_cast<std::size_t>(i)];
    cv::putText(image, name, {left + i * cell + 6, top - 8}, font, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(image, name, {8, top + i * cell + cell / 2 + 5}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    for (int j = 0; j < side; ++j) {
      const double samples = row_samples[static_cast<std::size_t>(i)];
      const double v = samples > 0 ? cells[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] / samples : 0.0;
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
  cv::putText(image, fmt::format("truth: sequences with >= {} samples", min_count), {10, top + side * cell + 32}, font,
              0.45, {60, 60, 60}, 1, cv::LINE_AA);
  png::save_mat(image, png);
}

std::string ap_table_markdown(const std::vector<std::pair<std::string, const StepMetrics*>>& rows) {
  std::vector<std::string> header = {"Method"};
  for (const Action a : data::all_actions) header.emplace_back(fmt::format("AP {}", data::to_code(a)));
  header.emplace_back("mAP");
  std::vector<std::vector<std::string>> cells;
  for (const auto& [name, metrics] : rows) {
    std::vector<std::string> row = {name};
    for (const ClassScores& s : metrics->classes) row.push_back(percent(s.ap));
    row.push_back(percent(metrics->mean_ap));
    cells.push_back(std::move(row));
  }
  return markdown_table(header, cells);
}

std::string sequence_table_markdown(const SequenceMetrics& metrics, std::uint64_t min_count) {
  const auto row = [](const std::string& name, const TopNCounts& c) {
    return std::vector<std::string>{name, std::to_string(c.count), percent(c.accuracy(1)), percent(c.accuracy(2)),
                                    percent(c.accuracy(3))};
  };
  std::vector<std::vector<std::string>> cells = {row("total", metrics.total)};
  for (const auto& [name, counts] : metrics.table(min_count)) cells.push_back(row(name, counts));
  return markdown_table({"Sequence", "Samples", "Top1", "Top2", "Top3"}, cells);
}

}  // namespace actseq::eval
