// Files and figure data of a prediction evaluation: precision-recall points and calibration bins (CSV, and the curves
// the figures draw), confusion matrices of ordered-sequence predictions (CSV, and the shares the heat maps show), and
// the paper's Tables II and III in Markdown. eval draws nothing: render turns the figure data into PNGs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "actseq/eval/prediction_metrics.hpp"

namespace actseq::eval {

// At most this many points per class go into pr_curves.csv: evenly spaced over the operating points, the first and
// last kept (a network's scores give one point per distinct value, up to millions).
inline constexpr std::size_t kMaxPrCsvPoints = 1000;
// Sequences with fewer truth samples than this are left out of Table III and folded into "other" in the heat maps.
inline constexpr std::uint64_t kMinSequenceSamples = 10;

// pr_curves.csv: class,threshold,precision,recall.
void write_pr_curves_csv(const StepMetrics& metrics, const std::filesystem::path& csv);
// calibration.csv: class,bin_lower,bin_upper,count,mean_predicted,observed_share.
void write_calibration_csv(const StepMetrics& metrics, const std::filesystem::path& csv);
// Every label, raw counts (rows truth, columns predicted).
void write_sequence_confusion_csv(const SequenceConfusion& matrix, const std::filesystem::path& csv);

// One class's curve as a figure draws it: points (x[i], y[i]) and the legend text.
struct ClassCurve {
  Action action = Action::cruise;
  std::string legend;
  std::vector<double> x;
  std::vector<double> y;
};

// One curve per class in data::all_actions order: every operating point (x recall, y precision), highest threshold
// first (none for a class without positives); legend "c  AP 85.3" ("-" without positives).
std::vector<ClassCurve> pr_curves(const StepMetrics& metrics);
// One curve per class: (x mean predicted probability, y observed share) of each calibration bin with samples, in bin
// order; legend "c  ECE 0.012".
std::vector<ClassCurve> reliability_curves(const StepMetrics& metrics);

// A sequence confusion as its heat map shows it: the labels with at least `min_truth_samples` truth samples, most
// frequent first, then "other" for the rest (when there are any); each cell the share of its row's truth samples
// (rows sum to `ranks`, an empty row is all 0).
struct ShownSequenceConfusion {
  std::vector<std::string> labels;
  std::vector<std::vector<double>> row_shares;  // [truth][predicted]
  std::size_t ranks = 1;
  std::uint64_t min_truth_samples = kMinSequenceSamples;
};
ShownSequenceConfusion shown_sequence_confusion(const SequenceConfusion& matrix,
                                                std::uint64_t min_truth_samples = kMinSequenceSamples);

// Table II: one row per named result, AP per class and mAP in percent ("-" where a class has no positives).
std::string ap_table_markdown(const std::vector<std::pair<std::string, const StepMetrics*>>& rows);
// Table III: total, then sequences with at least `min_count` samples by count: count, top-1, top-2, top-3 in percent.
std::string sequence_table_markdown(const SequenceMetrics& metrics, std::uint64_t min_count = kMinSequenceSamples);

}  // namespace actseq::eval
