// Files of a prediction evaluation: precision-recall curves and reliability diagrams (PNG and CSV), confusion
// matrices of ordered-sequence predictions (PNG and CSV), and the paper's Tables II and III in Markdown.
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

// pr_curves.png (one curve per class, AP in the legend) and pr_curves.csv (class,threshold,precision,recall).
void write_pr_curves(const StepMetrics& metrics, const std::filesystem::path& png, const std::filesystem::path& csv,
                     const std::string& title);
// reliability.png (observed share against mean predicted probability per bin, ECE in the legend) and
// calibration.csv (class,bin_lower,bin_upper,count,mean_predicted,observed_share).
void write_reliability(const StepMetrics& metrics, const std::filesystem::path& png, const std::filesystem::path& csv,
                       const std::string& title);
// CSV: every label, raw counts (rows truth, columns predicted). PNG: the labels with at least `min_count` truth
// samples, most frequent first, in percent of the row's samples (top-2 rows sum to 200 %), the rest under "other".
void write_sequence_confusion(const SequenceConfusion& matrix, const std::filesystem::path& png,
                              const std::filesystem::path& csv, const std::string& title, std::uint64_t min_count = 10);

// Table II: one row per named result, AP per class and mAP in percent ("-" where a class has no positives).
std::string ap_table_markdown(const std::vector<std::pair<std::string, const StepMetrics*>>& rows);
// Table III: total, then sequences with at least `min_count` samples by count: count, top-1, top-2, top-3 in percent.
std::string sequence_table_markdown(const SequenceMetrics& metrics, std::uint64_t min_count = 10);

}  // namespace actseq::eval
