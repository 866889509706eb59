#include "actseq/eval/bootstrap.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "actseq/core/error.hpp"

namespace actseq::eval {

void BootstrapOptions::validate() const {
  if (resamples < 2) throw ConfigError(fmt::format("bootstrap: {} resamples give no spread (at least 2)", resamples));
  if (!(confidence > 0 && confidence < 1))
    throw ConfigError(fmt::format("bootstrap: confidence {} is not in (0, 1)", confidence));
}

WeightedApScorer::WeightedApScorer(const ProbabilityRows& probabilities, std::span<const Action> truth) {
  const std::size_t steps = probabilities.steps;
  if (steps == 0 || probabilities.values.size() % (steps * action_count) != 0)
    throw ConfigError(fmt::format("bootstrap: {} probabilities are not rows of {} steps x {} classes",
                                  probabilities.values.size(), steps, action_count));
  const std::size_t pairs = probabilities.values.size() / action_count;
  if (truth.size() != pairs)
    throw ConfigError(fmt::format("bootstrap: {} truth labels for {} (sample, step) pairs", truth.size(), pairs));
  samples_ = pairs / steps;
  std::vector<std::uint32_t> order(pairs);
  for (std::size_t c = 0; c < action_count; ++c) {
    const auto score = [&](std::uint32_t pair) { return probabilities.values[pair * action_count + c]; };
    std::iota(order.begin(), order.end(), 0U);
    // Stable and descending, as average_precision sorts, so equal scores form the same operating points.
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return score(a) > score(b); });
    ClassOrder& o = classes_[c];
    o.sample.resize(pairs);
    o.positive.resize(pairs);
    o.ends_tie_group.resize(pairs);
    for (std::size_t k = 0; k < pairs; ++k) {
      o.sample[k] = static_cast<std::uint32_t>(order[k] / steps);
      o.positive[k] = truth[order[k]] == data::all_actions[c] ? 1 : 0;
      o.ends_tie_group[k] = k + 1 == pairs || score(order[k + 1]) != score(order[k]) ? 1 : 0;
    }
  }
}

WeightedAp WeightedApScorer::score(std::span<const std::uint32_t> weight_of_sample) const {
  if (weight_of_sample.size() != samples_)
    throw ConfigError(fmt::format("bootstrap: {} weights for {} samples", weight_of_sample.size(), samples_));
  WeightedAp out;
  double ap_sum = 0;
  std::size_t ap_classes = 0;
  for (std::size_t c = 0; c < action_count; ++c) {
    const ClassOrder& o = classes_[c];
    double positives = 0;
    for (std::size_t k = 0; k < o.sample.size(); ++k)
      if (o.positive[k] != 0) positives += weight_of_sample[o.sample[k]];
    if (positives == 0) continue;
    double true_positives = 0, seen = 0, previous_recall = 0, ap = 0;
    for (std::size_t k = 0; k < o.sample.size(); ++k) {
      const double w = weight_of_sample[o.sample[k]];
      seen += w;
      if (o.positive[k] != 0) true_positives += w;
      if (o.ends_tie_group[k] == 0 || seen == 0) continue;  // nothing drawn yet: recall is still 0
      const double recall = true_positives / positives;
      ap += (recall - previous_recall) * (true_positives / seen);
      previous_recall = recall;
    }
    out.ap[c] = ap;
    ap_sum += ap;
    ++ap_classes;
  }
  if (ap_classes > 0) out.mean_ap = ap_sum / static_cast<double>(ap_classes);
  return out;
}

namespace {

// The percentile interval of `values` (sorted here), linear between order statistics.
std::optional<Interval> percentile_interval(std::vector<double> values, double confidence) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const auto quantile = [&](double q) {
    const double at = q * static_cast<double>(values.size() - 1);
    const auto below = static_cast<std::size_t>(std::floor(at));
    const std::size_t above = std::min(below + 1, values.size() - 1);
    return values[below] + (at - static_cast<double>(below)) * (values[above] - values[below]);
  };
  const double tail = (1 - confidence) / 2;
  return Interval{quantile(tail), quantile(1 - tail)};
}

}  // namespace

BootstrapSpread bootstrap_by_group(const ProbabilityRows& probabilities, std::span<const Action> truth,
                                   std::span<const std::uint32_t> group_of_sample,
                                   std::span<const SequenceOutcomeFlags> outcomes, const BootstrapOptions& options) {
  options.validate();
  const WeightedApScorer scorer(probabilities, truth);
  const std::size_t samples = scorer.samples();
  if (group_of_sample.size() != samples || outcomes.size() != samples)
    throw ConfigError(fmt::format("bootstrap: {} samples, {} vehicle ids, {} outcomes", samples, group_of_sample.size(),
                                  outcomes.size()));
  const std::size_t groups =
      samples == 0 ? 0 : std::size_t{*std::max_element(group_of_sample.begin(), group_of_sample.end())} + 1;
  std::vector<std::vector<std::uint32_t>> samples_of_group(groups);
  for (std::size_t i = 0; i < samples; ++i)
    samples_of_group[group_of_sample[i]].push_back(static_cast<std::uint32_t>(i));
  for (std::size_t g = 0; g < groups; ++g)
    if (samples_of_group[g].empty())
      throw ConfigError(fmt::format("bootstrap: vehicle id {} has no sample (ids must be 0 .. {})", g, groups - 1));

  BootstrapSpread out;
  out.resamples = options.resamples;
  out.groups = groups;
  out.confidence = options.confidence;
  std::vector<double> mean_ap, top1, maneuver_top1;
  std::array<std::vector<double>, action_count> ap;
  std::mt19937_64 random(options.seed);
  std::uniform_int_distribution<std::size_t> draw_group(0, groups == 0 ? 0 : groups - 1);
  std::vector<std::uint32_t> draws(groups), weight(samples);
  for (std::size_t r = 0; r < options.resamples && groups > 0; ++r) {
    std::fill(draws.begin(), draws.end(), 0U);
    for (std::size_t g = 0; g < groups; ++g) ++draws[draw_group(random)];
    double scored = 0, hits = 0, maneuvers = 0, maneuver_hits = 0;
    for (std::size_t g = 0; g < groups; ++g)
      for (std::uint32_t i : samples_of_group[g]) {
        weight[i] = draws[g];
        if (!outcomes[i].scored) continue;
        scored += draws[g];
        hits += outcomes[i].top1_hit ? draws[g] : 0;
        if (!outcomes[i].maneuver) continue;
        maneuvers += draws[g];
        maneuver_hits += outcomes[i].top1_hit ? draws[g] : 0;
      }
    const WeightedAp scores = scorer.score(weight);
    if (scores.mean_ap) mean_ap.push_back(*scores.mean_ap);
    for (std::size_t c = 0; c < action_count; ++c)
      if (scores.ap[c]) ap[c].push_back(*scores.ap[c]);
    if (scored > 0) top1.push_back(hits / scored);
    if (maneuvers > 0) maneuver_top1.push_back(maneuver_hits / maneuvers);
  }
  out.mean_ap = percentile_interval(std::move(mean_ap), options.confidence);
  for (std::size_t c = 0; c < action_count; ++c) out.ap[c] = percentile_interval(std::move(ap[c]), options.confidence);
  out.top1 = percentile_interval(std::move(top1), options.confidence);
  out.maneuver_top1 = percentile_interval(std::move(maneuver_top1), options.confidence);
  return out;
}

}  // namespace actseq::eval
