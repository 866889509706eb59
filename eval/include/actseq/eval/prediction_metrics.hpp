// Scores of predicted per-step action probabilities (the paper's "Evaluation Approach", Tables II and III): AP per
// class over all (sample, step) pairs and their mean, precision-recall curves, calibration (a planner consumes
// these probabilities, so they should mean what they say), and top-N accuracy of decoded ordered sequences with
// their confusion matrices. Inputs are plain probabilities, labels and sequence lists: no model, no decoder.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/eval/metrics.hpp"

namespace actseq::eval {

inline constexpr std::size_t kCalibrationBins = 10;  // equal width over [0, 1]
inline constexpr std::size_t kTopRanks = 3;          // top-1, top-2, top-3

// Probabilities of `samples` x `steps` x 5 classes, step-major within a sample, samples in order.
struct ProbabilityRows {
  std::span<const float> values;
  std::size_t steps = 30;
  std::size_t samples() const { return steps == 0 ? 0 : values.size() / (steps * action_count); }
};

// One operating point: steps scoring >= threshold are called positive.
struct PrCurvePoint {
  double threshold = 0;
  double precision = 0;
  double recall = 0;
};

// Precision and recall at every distinct score, highest threshold first (scikit-learn's precision_recall_curve
// without its appended (recall 0, precision 1) end). Empty when there are no positives.
std::vector<PrCurvePoint> precision_recall_curve(std::span<const double> scores,
                                                 std::span<const std::uint8_t> positive);

// Probabilities in [lower, upper) (the last bin includes 1): how many, their mean, and how often the class was true.
struct CalibrationBin {
  double lower = 0;
  double upper = 0;
  std::uint64_t count = 0;
  double mean_predicted = 0;  // 0 in an empty bin
  double observed_share = 0;  // 0 in an empty bin
};

struct ClassScores {
  std::uint64_t positives = 0;  // (sample, step) pairs whose truth is this class
  std::optional<double> ap;     // nullopt when the class never occurs in the truth
  std::vector<PrCurvePoint> pr_curve;
  std::vector<CalibrationBin> calibration;
  double ece = 0;  // expected calibration error: sum over bins of count / N x |observed share - mean predicted|
};

struct StepMetrics {
  std::uint64_t pairs = 0;  // (sample, step) pairs scored
  std::array<ClassScores, action_count> classes;
  // Unweighted mean of the classes' AP. A class that never occurs in the truth has no AP and is left out of the
  // mean (ap_classes says how many went in); nullopt when none occurs.
  std::optional<double> mean_ap;
  std::size_t ap_classes = 0;
  double mean_ece = 0;  // unweighted mean over the five classes
};

// `truth` holds samples x steps actions in the order of `probabilities`. ConfigError when the sizes disagree.
StepMetrics score_steps(const ProbabilityRows& probabilities, std::span<const Action> truth);

// --- ordered sequences ---

using ActionSequence = std::vector<Action>;

struct TopNCounts {
  std::uint64_t count = 0;
  std::array<std::uint64_t, kTopRanks> hits{};  // hits[n - 1]: truth among the first n predictions
  double accuracy(std::size_t n) const;         // hits / count; 0 when count is 0
};

// Sequence-class confusion: rows are truth sequences, columns predicted ones, both in `labels` (ordered by how
// often they are the truth, then by how often they are predicted, then by name). In the top-2 matrix every sample
// adds its first two predictions to its row, so rows sum to twice their count (the paper's Fig. "top-2").
struct SequenceConfusion {
  std::size_t ranks = 1;
  std::vector<std::string> labels;
  std::vector<std::uint64_t> truth_counts;         // samples per truth label (row sums / ranks)
  std::vector<std::vector<std::uint64_t>> counts;  // [truth][predicted]
};

struct SequenceMetrics {
  TopNCounts total;
  // The samples whose truth is not plain cruise: where a predictor must do more than say "c" (beyond the paper; the
  // map heuristic is the bar to beat there).
  TopNCounts maneuvers;
  std::map<std::string, TopNCounts> per_sequence;  // keyed data::format_sequence(truth), e.g. "c,ll"
  SequenceConfusion top1;
  SequenceConfusion top2;
  // Table III's rows: sequences with at least `min_count` samples, most frequent first (equal counts by name).
  std::vector<std::pair<std::string, TopNCounts>> table(std::uint64_t min_count = 10) const;
};

// ranked[i]: the predicted sequences of sample i, best first (fewer than 3 are misses at the missing ranks). A truth
// of more than two actions is a miss unless the three-action decoder proposed it. ConfigError when sizes disagree.
SequenceMetrics score_sequences(std::span<const ActionSequence> truth,
                                std::span<const std::vector<ActionSequence>> ranked);

}  // namespace actseq::eval
