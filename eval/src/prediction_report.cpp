#include "actseq/eval/prediction_report.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "actseq/core/atomic_file.hpp"
#include "actseq/eval/report.hpp"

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

void write_pr_curves_csv(const StepMetrics& metrics, const std::filesystem::path& csv) {
  std::string out = "class,threshold,precision,recall\n";
  for (std::size_t c = 0; c < action_count; ++c) {
    const ClassScores& s = metrics.classes[c];
    const auto code = data::to_code(data::all_actions[c]);
    for (const std::size_t i : thinned(s.pr_curve.size(), kMaxPrCsvPoints)) {
      const PrCurvePoint& p = s.pr_curve[i];
      out += fmt::format("{},{},{},{}\n", code, p.threshold, p.precision, p.recall);
    }
  }
  write_file_atomically(csv, out);
}

void write_calibration_csv(const StepMetrics& metrics, const std::filesystem::path& csv) {
  std::string out = "class,bin_lower,bin_upper,count,mean_predicted,observed_share\n";
  for (std::size_t c = 0; c < action_count; ++c) {
    const auto code = data::to_code(data::all_actions[c]);
    for (const CalibrationBin& b : metrics.classes[c].calibration)
      out += fmt::format("{},{},{},{},{},{}\n", code, b.lower, b.upper, b.count, b.mean_predicted, b.observed_share);
  }
  write_file_atomically(csv, out);
}

void write_sequence_confusion_csv(const SequenceConfusion& matrix, const std::filesystem::path& csv) {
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
}

std::vector<ClassCurve> pr_curves(const StepMetrics& metrics) {
  std::vector<ClassCurve> curves;
  for (std::size_t c = 0; c < action_count; ++c) {
    const ClassScores& s = metrics.classes[c];
    const Action action = data::all_actions[c];
    ClassCurve curve{action, fmt::format("{}  AP {}", data::to_code(action), percent(s.ap)), {}, {}};
    for (const PrCurvePoint& p : s.pr_curve) {
      curve.x.push_back(p.recall);
      curve.y.push_back(p.precision);
    }
    curves.push_back(std::move(curve));
  }
  return curves;
}

std::vector<ClassCurve> reliability_curves(const StepMetrics& metrics) {
  std::vector<ClassCurve> curves;
  for (std::size_t c = 0; c < action_count; ++c) {
    const ClassScores& s = metrics.classes[c];
    const Action action = data::all_actions[c];
    ClassCurve curve{action, fmt::format("{}  ECE {:.3f}", data::to_code(action), s.ece), {}, {}};
    for (const CalibrationBin& b : s.calibration) {
      if (b.count == 0) continue;  // an empty bin has no mean to place
      curve.x.push_back(b.mean_predicted);
      curve.y.push_back(b.observed_share);
    }
    curves.push_back(std::move(curve));
  }
  return curves;
}

ShownSequenceConfusion shown_sequence_confusion(const SequenceConfusion& matrix, std::uint64_t min_truth_samples) {
  const std::size_t n = matrix.labels.size();
  // Shown: labels with enough truth samples (labels are ordered by truth count), the rest folded into "other".
  std::size_t shown = 0;
  while (shown < n && matrix.truth_counts[shown] >= min_truth_samples) ++shown;
  const bool has_other = shown < n;
  const std::size_t m = shown + (has_other ? 1 : 0);
  const auto group = [&](std::size_t k) { return std::min(k, shown); };
  std::vector<std::vector<double>> cells(m, std::vector<double>(m, 0.0));
  std::vector<double> row_samples(m, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    row_samples[group(i)] += static_cast<double>(matrix.truth_counts[i]);
    for (std::size_t j = 0; j < n; ++j) cells[group(i)][group(j)] += static_cast<double>(matrix.counts[i][j]);
  }
  ShownSequenceConfusion out;
  out.labels.assign(matrix.labels.begin(), matrix.labels.begin() + static_cast<std::ptrdiff_t>(shown));
  if (has_other) out.labels.emplace_back("other");
  out.row_shares = std::move(cells);
  for (std::size_t i = 0; i < m; ++i)
    for (double& share : out.row_shares[i]) share = row_samples[i] > 0 ? share / row_samples[i] : 0.0;
  out.ranks = matrix.ranks;
  out.min_truth_samples = min_truth_samples;
  return out;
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
