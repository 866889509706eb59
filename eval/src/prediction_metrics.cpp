#include "actseq/eval/prediction_metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "actseq/core/error.hpp"

namespace actseq::eval {

std::vector<PrCurvePoint> precision_recall_curve(std::span<const double> scores,
                                                 std::span<const std::uint8_t> positive) {
  if (scores.size() != positive.size()) throw ConfigError("precision_recall_curve: scores and labels differ in length");
  const auto positives =
      static_cast<std::size_t>(std::count_if(positive.begin(), positive.end(), [](auto v) { return v != 0; }));
  std::vector<PrCurvePoint> out;
  if (positives == 0) return out;
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  std::size_t true_positives = 0, seen = 0;
  for (std::size_t k = 0; k < order.size();) {
    const double threshold = scores[order[k]];
    while (k < order.size() && scores[order[k]] == threshold) {  // ties form one operating point, as in AP
      true_positives += positive[order[k]] != 0;
      ++seen;
      ++k;
    }
    out.push_back({threshold, static_cast<double>(true_positives) / static_cast<double>(seen),
                   static_cast<double>(true_positives) / static_cast<double>(positives)});
  }
  return out;
}

namespace {

std::vector<CalibrationBin> calibration_bins(std::span<const double> scores, std::span<const std::uint8_t> positive,
                                             double& ece) {
  std::vector<CalibrationBin> bins(kCalibrationBins);
  std::vector<double> sum_predicted(kCalibrationBins, 0.0);
  std::vector<std::uint64_t> positives(kCalibrationBins, 0);
  for (std::size_t b = 0; b < kCalibrationBins; ++b) {
    bins[b].lower = static_cast<double>(b) / kCalibrationBins;
    bins[b].upper = static_cast<double>(b + 1) / kCalibrationBins;
  }
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const auto b =
        std::min(kCalibrationBins - 1, static_cast<std::size_t>(std::max(0.0, scores[i]) * kCalibrationBins));
    ++bins[b].count;
    sum_predicted[b] += scores[i];
    positives[b] += positive[i] != 0;
  }
  ece = 0;
  for (std::size_t b = 0; b < kCalibrationBins; ++b) {
    if (bins[b].count == 0) continue;
    const auto n = static_cast<double>(bins[b].count);
    bins[b].mean_predicted = sum_predicted[b] / n;
    bins[b].observed_share = static_cast<double>(positives[b]) / n;
    ece += n / static_cast<double>(scores.size()) * std::abs(bins[b].observed_share - bins[b].mean_predicted);
  }
  return bins;
}

}  // namespace

StepMetrics score_steps(const ProbabilityRows& probabilities, std::span<const Action> truth) {
  const std::size_t row = probabilities.steps * action_count;
  if (probabilities.steps == 0 || probabilities.values.size() % row != 0)
    throw ConfigError(fmt::format("score_steps: {} probabilities are not rows of {} steps x {} classes",
                                  probabilities.values.size(), probabilities.steps, action_count));
  const std::size_t pairs = probabilities.values.size() / action_count;
  if (truth.size() != pairs)
    throw ConfigError(fmt::format("score_steps: {} truth labels for {} (sample, step) pairs", truth.size(), pairs));
  StepMetrics out;
  out.pairs = pairs;
  std::vector<double> scores(pairs);
  std::vector<std::uint8_t> positive(pairs);
  double ap_sum = 0, ece_sum = 0;
  for (std::size_t c = 0; c < action_count; ++c) {
    const Action a = data::all_actions[c];
    for (std::size_t i = 0; i < pairs; ++i) {
      scores[i] = probabilities.values[i * action_count + c];
      positive[i] = truth[i] == a ? 1 : 0;
    }
    ClassScores& s = out.classes[c];
    s.positives = static_cast<std::uint64_t>(std::count(positive.begin(), positive.end(), std::uint8_t{1}));
    s.ap = average_precision(scores, positive);
    s.pr_curve = precision_recall_curve(scores, positive);
    s.calibration = calibration_bins(scores, positive, s.ece);
    if (s.ap) {
      ap_sum += *s.ap;
      ++out.ap_classes;
    }
    ece_sum += s.ece;
  }
  if (out.ap_classes > 0) out.mean_ap = ap_sum / static_cast<double>(out.ap_classes);
  out.mean_ece = ece_sum / static_cast<double>(action_count);
  return out;
}

double TopNCounts::accuracy(std::size_t n) const {
  if (count == 0 || n == 0 || n > kTopRanks) return 0.0;
  return static_cast<double>(hits[n - 1]) / static_cast<double>(count);
}

std::vector<std::pair<std::string, TopNCounts>> SequenceMetrics::table(std::uint64_t min_count) const {
  std::vector<std::pair<std::string, TopNCounts>> rows;
  for (const auto& [name, counts] : per_sequence)
    if (counts.count >= min_count) rows.emplace_back(name, counts);
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& a, const auto& b) { return a.second.count > b.second.count; });
  return rows;
}

namespace {

SequenceConfusion confusion(std::span<const ActionSequence> truth, std::span<const std::vector<ActionSequence>> ranked,
                            std::size_t ranks) {
  std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> seen;  // name -> (as truth, as prediction)
  for (std::size_t i = 0; i < truth.size(); ++i) {
    ++seen[data::format_sequence(truth[i])].first;
    for (std::size_t r = 0; r < ranks && r < ranked[i].size(); ++r) ++seen[data::format_sequence(ranked[i][r])].second;
  }
  SequenceConfusion out;
  out.ranks = ranks;
  for (const auto& [name, counts] : seen) out.labels.push_back(name);
  std::stable_sort(out.labels.begin(), out.labels.end(), [&](const std::string& a, const std::string& b) {
    return seen[a] > seen[b];  // truth count first, then prediction count; names already in order
  });
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t k = 0; k < out.labels.size(); ++k) index[out.labels[k]] = k;
  out.truth_counts.assign(out.labels.size(), 0);
  out.counts.assign(out.labels.size(), std::vector<std::uint64_t>(out.labels.size(), 0));
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const std::size_t row = index.at(data::format_sequence(truth[i]));
    ++out.truth_counts[row];
    for (std::size_t r = 0; r < ranks && r < ranked[i].size(); ++r)
      ++out.counts[row][index.at(data::format_sequence(ranked[i][r]))];
  }
  return out;
}

}  // namespace

SequenceMetrics score_sequences(std::span<const ActionSequence> truth,
                                std::span<const std::vector<ActionSequence>> ranked) {
  if (truth.size() != ranked.size())
    throw ConfigError(fmt::format("score_sequences: {} truth sequences, {} ranked lists", truth.size(), ranked.size()));
  SequenceMetrics out;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i].empty()) throw ConfigError(fmt::format("score_sequences: sample {} has an empty truth sequence", i));
    TopNCounts& row = out.per_sequence[data::format_sequence(truth[i])];
    const bool maneuver = truth[i] != ActionSequence{Action::cruise};
    ++row.count;
    ++out.total.count;
    if (maneuver) ++out.maneuvers.count;
    const auto& predictions = ranked[i];
    const auto hit = std::find(predictions.begin(), predictions.end(), truth[i]);
    if (hit == predictions.end()) continue;
    const auto rank = static_cast<std::size_t>(hit - predictions.begin());  // 0-based
    for (std::size_t n = rank + 1; n <= kTopRanks; ++n) {
      ++row.hits[n - 1];
      ++out.total.hits[n - 1];
      if (maneuver) ++out.maneuvers.hits[n - 1];
    }
  }
  out.top1 = confusion(truth, ranked, 1);
  out.top2 = confusion(truth, ranked, 2);
  return out;
}

}  // namespace actseq::eval
