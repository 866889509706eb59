// Classification metrics over the five actions: confusion matrix, precision/recall/F1, average precision.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "actseq/data/action.hpp"

namespace actseq::eval {

using data::Action;
using data::action_count;

// Rows: truth, columns: prediction.
class ConfusionMatrix {
 public:
  void add(Action truth, Action predicted, std::uint64_t count = 1);
  void merge(const ConfusionMatrix& other);
  std::uint64_t at(Action truth, Action predicted) const { return counts_[index(truth)][index(predicted)]; }
  // Every count: [truth][predicted], both in data::all_actions order.
  const std::array<std::array<std::uint64_t, action_count>, action_count>& counts() const { return counts_; }
  std::uint64_t total() const;
  std::uint64_t truth_count(Action a) const;
  std::uint64_t predicted_count(Action a) const;

  double accuracy() const;                          // 0 when empty
  std::optional<double> precision(Action a) const;  // nullopt when nothing was predicted as a
  std::optional<double> recall(Action a) const;     // nullopt when a never occurs in truth
  std::optional<double> f1(Action a) const;         // nullopt when both are undefined
  // Row-normalised (each truth row sums to 1; empty rows stay 0).
  std::array<std::array<double, action_count>, action_count> row_normalised() const;

 private:
  static std::size_t index(Action a) { return static_cast<std::size_t>(a); }
  std::array<std::array<std::uint64_t, action_count>, action_count> counts_{};
};

// Non-interpolated average precision of scores for a binary truth (scikit-learn's average_precision_score):
// sum over thresholds of (R_n - R_{n-1}) * P_n, tied scores form one threshold. nullopt when no positives;
// ConfigError on a non-finite score.
std::optional<double> average_precision(std::span<const double> scores, std::span<const std::uint8_t> positive);

// A maximal run of one action in a per-step sequence: steps [begin, end).
struct ActionRun {
  Action action;
  std::size_t begin;
  std::size_t end;
};
std::vector<ActionRun> runs(std::span<const Action> per_step);

// For each truth run of `action`, the predicted run of the same action that overlaps it most: start and end
// differences (predicted - truth), in steps, or in seconds when `times_s` (one per step) is given. A boundary at
// the first or last step is where the sequence was cut, not where the maneuver starts or ends: it is not measured.
// Truth runs with no overlapping prediction are counted as missed.
struct BoundaryErrors {
  std::vector<double> start;
  std::vector<double> end;
  std::size_t matched = 0;
  std::size_t missed = 0;

  void merge(const BoundaryErrors& other);  // appends other's errors after these
};
void add_boundary_errors(std::span<const Action> truth, std::span<const Action> predicted, Action action,
                         BoundaryErrors& out, std::span<const double> times_s = {});

// Quantile (linear interpolation) of a copy of the values; nullopt when empty.
std::optional<double> quantile(std::vector<double> values, double q);

}  // namespace actseq::eval
