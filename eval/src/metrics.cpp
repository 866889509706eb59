#include "actseq/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "actseq/core/error.hpp"

namespace actseq::eval {

void ConfusionMatrix::add(Action truth, Action predicted, std::uint64_t count) {
  counts_[index(truth)][index(predicted)] += count;
}

void ConfusionMatrix::merge(const ConfusionMatrix& other) {
  for (std::size_t i = 0; i < action_count; ++i)
    for (std::size_t j = 0; j < action_count; ++j) counts_[i][j] += other.counts_[i][j];
}

std::uint64_t ConfusionMatrix::total() const {
  std::uint64_t sum = 0;
  for (const auto& row : counts_) sum += std::accumulate(row.begin(), row.end(), std::uint64_t{0});
  return sum;
}

std::uint64_t ConfusionMatrix::truth_count(Action a) const {
  const auto& row = counts_[index(a)];
  return std::accumulate(row.begin(), row.end(), std::uint64_t{0});
}

std::uint64_t ConfusionMatrix::predicted_count(Action a) const {
  std::uint64_t sum = 0;
  for (const auto& row : counts_) sum += row[index(a)];
  return sum;
}

double ConfusionMatrix::accuracy() const {
  const std::uint64_t n = total();
  if (n == 0) return 0.0;
  std::uint64_t diagonal = 0;
  for (std::size_t i = 0; i < action_count; ++i) diagonal += counts_[i][i];
  return static_cast<double>(diagonal) / static_cast<double>(n);
}

std::optional<double> ConfusionMatrix::precision(Action a) const {
  const std::uint64_t predicted = predicted_count(a);
  if (predicted == 0) return std::nullopt;
  return static_cast<double>(at(a, a)) / static_cast<double>(predicted);
}

std::optional<double> ConfusionMatrix::recall(Action a) const {
  const std::uint64_t truth = truth_count(a);
  if (truth == 0) return std::nullopt;
  return static_cast<double>(at(a, a)) / static_cast<double>(truth);
}

std::optional<double> ConfusionMatrix::f1(Action a) const {
  const auto p = precision(a);
  const auto r = recall(a);
  if (!p && !r) return std::nullopt;
  const double pv = p.value_or(0.0), rv = r.value_or(0.0);
  return pv + rv > 0 ? 2 * pv * rv / (pv + rv) : 0.0;
}

std::array<std::array<double, action_count>, action_count> ConfusionMatrix::row_normalised() const {
  std::array<std::array<double, action_count>, action_count> out{};
  for (std::size_t i = 0; i < action_count; ++i) {
    const double row = static_cast<double>(std::accumulate(counts_[i].begin(), counts_[i].end(), std::uint64_t{0}));
    for (std::size_t j = 0; j < action_count; ++j) out[i][j] = row > 0 ? static_cast<double>(counts_[i][j]) / row : 0.0;
  }
  return out;
}

std::optional<double> average_precision(std::span<const double> scores, std::span<const std::uint8_t> positive) {
  if (scores.size() != positive.size()) throw ConfigError("average_precision: scores and labels differ in length");
  // A NaN never equals itself, so the tie loop below could not pass it: refuse non-finite scores up front.
  for (std::size_t i = 0; i < scores.size(); ++i)
    if (!std::isfinite(scores[i]))
      throw ConfigError("average_precision: score " + std::to_string(i) + " is not finite");
  const std::size_t positives =
      static_cast<std::size_t>(std::count_if(positive.begin(), positive.end(), [](auto v) { return v != 0; }));
  if (positives == 0) return std::nullopt;
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  double ap = 0, previous_recall = 0;
  std::size_t true_positives = 0, seen = 0;
  for (std::size_t k = 0; k < order.size();) {
    const double threshold = scores[order[k]];
    while (k < order.size() && scores[order[k]] == threshold) {  // ties form one operating point
      true_positives += positive[order[k]] != 0;
      ++seen;
      ++k;
    }
    const double recall = static_cast<double>(true_positives) / static_cast<double>(positives);
    const double precision = static_cast<double>(true_positives) / static_cast<double>(seen);
    ap += (recall - previous_recall) * precision;
    previous_recall = recall;
  }
  return ap;
}

std::vector<ActionRun> runs(std::span<const Action> per_step) {
  std::vector<ActionRun> out;
  for (std::size_t i = 0; i < per_step.size(); ++i) {
    if (out.empty() || out.back().action != per_step[i])
      out.push_back({per_step[i], i, i + 1});
    else
      out.back().end = i + 1;
  }
  return out;
}

void add_boundary_errors(std::span<const Action> truth, std::span<const Action> predicted, Action action,
                         BoundaryErrors& out, std::span<const double> times_s) {
  if (truth.size() != predicted.size() || (!times_s.empty() && times_s.size() != truth.size()))
    throw ConfigError("add_boundary_errors: sequences differ in length");
  const auto at = [&](std::size_t step) {
    if (!times_s.empty()) return times_s[std::min(step, times_s.size() - 1)];
    return static_cast<double>(step);
  };
  // An end boundary sits between the run's last step and the next one: measured at the next step's time.
  const auto predicted_runs = runs(predicted);
  for (const ActionRun& t : runs(truth)) {
    if (t.action != action) continue;
    const ActionRun* best = nullptr;
    std::size_t best_overlap = 0;
    for (const ActionRun& p : predicted_runs) {
      if (p.action != action) continue;
      const std::size_t lo = std::max(t.begin, p.begin), hi = std::min(t.end, p.end);
      if (hi > lo && hi - lo > best_overlap) {
        best_overlap = hi - lo;
        best = &p;
      }
    }
    if (!best) {
      ++out.missed;
      continue;
    }
    ++out.matched;
    const std::size_t n = truth.size();
    if (t.begin > 0 && best->begin > 0) out.start.push_back(at(best->begin) - at(t.begin));
    if (t.end < n && best->end < n) out.end.push_back(at(best->end) - at(t.end));
  }
}

void BoundaryErrors::merge(const BoundaryErrors& other) {
  start.insert(start.end(), other.start.begin(), other.start.end());
  end.insert(end.end(), other.end.begin(), other.end.end());
  matched += other.matched;
  missed += other.missed;
}

std::optional<double> quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

}  // namespace actseq::eval
