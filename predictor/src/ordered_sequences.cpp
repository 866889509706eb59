#include "actseq/predictor/ordered_sequences.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "actseq/core/error.hpp"

namespace actseq::predictor {

namespace {

using data::action_count;

// Class-order key of a candidate: a single action sorts before the pairs it begins.
bool ranks_before_in_class_order(const ScoredSequence& a, const ScoredSequence& b) {
  return std::lexicographical_compare(a.actions.begin(), a.actions.end(), b.actions.begin(), b.actions.end());
}

// The triple (a, b, c) at its best pair of switches: a on steps 0 .. s1, b on s1 + 1 .. s2, c on s2 + 1 .. the
// end; for each s1 the middle block's minimum grows by one step at a time, so the search is steps^2 / 2.
template <typename Probability>
ScoredSequence best_triple(const std::vector<double>& prefix_min_a, const Probability& p, std::size_t b,
                           const std::vector<double>& suffix_min_c, const std::array<std::size_t, 3>& classes) {
  const std::size_t steps = prefix_min_a.size();
  double best = -1;
  std::size_t best_second = 0, best_third = 0;
  for (std::size_t last_of_first = 0; last_of_first + 2 < steps; ++last_of_first) {
    double middle_min = std::numeric_limits<double>::infinity();
    for (std::size_t last_of_middle = last_of_first + 1; last_of_middle + 1 < steps; ++last_of_middle) {
      middle_min = std::min(middle_min, p(last_of_middle, b));
      const double score = prefix_min_a[last_of_first] * middle_min * suffix_min_c[last_of_middle + 1];
      if (score > best) {  // strict: the earliest switches of equal scores
        best = score;
        best_second = last_of_first + 1;
        best_third = last_of_middle + 1;
      }
    }
  }
  return {{data::all_actions[classes[0]], data::all_actions[classes[1]], data::all_actions[classes[2]]},
          best,
          best_second,
          best_third};
}

}  // namespace

std::vector<ScoredSequence> most_likely_sequences(std::span<const float> probabilities, std::size_t count,
                                                  std::size_t max_actions) {
  if (probabilities.empty() || probabilities.size() % action_count != 0)
    throw ConfigError(fmt::format("ordered sequences: {} probabilities are not steps x {} classes",
                                  probabilities.size(), action_count));
  if (count == 0) throw ConfigError("ordered sequences: asked for 0 sequences");
  if (max_actions == 0 || max_actions > kMaxSequenceActions)
    throw ConfigError(
        fmt::format("ordered sequences: sequences of at most {} actions asked for; 1, 2 or 3 are known", max_actions));
  const std::size_t steps = probabilities.size() / action_count;
  for (std::size_t i = 0; i < probabilities.size(); ++i)
    if (!std::isfinite(probabilities[i]))
      throw ConfigError(fmt::format("ordered sequences: probability of step {} class {} is not finite",
                                    i / action_count, data::to_code(data::all_actions[i % action_count])));
  const auto p = [&](std::size_t step, std::size_t cls) {
    return static_cast<double>(probabilities[step * action_count + cls]);
  };

  // prefix_min[c][t] = min p(c) over steps 0..t; suffix_min[c][t] = min p(c) over steps t..steps-1.
  std::array<std::vector<double>, action_count> prefix_min, suffix_min;
  for (std::size_t c = 0; c < action_count; ++c) {
    prefix_min[c].resize(steps);
    suffix_min[c].resize(steps);
    for (std::size_t t = 0; t < steps; ++t)
      prefix_min[c][t] = t == 0 ? p(t, c) : std::min(prefix_min[c][t - 1], p(t, c));
    for (std::size_t t = steps; t-- > 0;)
      suffix_min[c][t] = t + 1 == steps ? p(t, c) : std::min(suffix_min[c][t + 1], p(t, c));
  }

  std::vector<ScoredSequence> candidates;
  candidates.reserve(max_actions > 2 ? kOrderedSequenceCandidatesWithTriples : kOrderedSequenceCandidates);
  for (std::size_t a = 0; a < action_count; ++a) {
    candidates.push_back({{data::all_actions[a]}, prefix_min[a][steps - 1], std::nullopt, std::nullopt});
    if (steps < 2 || max_actions < 2) continue;
    for (std::size_t b = 0; b < action_count; ++b) {
      if (b == a) continue;
      double best = -1;
      std::size_t best_switch = 0;
      for (std::size_t last_of_first = 0; last_of_first + 1 < steps; ++last_of_first) {
        const double score = prefix_min[a][last_of_first] * suffix_min[b][last_of_first + 1];
        if (score > best) {  // strict: the earliest switch of equal scores
          best = score;
          best_switch = last_of_first + 1;
        }
      }
      candidates.push_back({{data::all_actions[a], data::all_actions[b]}, best, best_switch, std::nullopt});
      if (steps < 3 || max_actions < 3) continue;
      for (std::size_t c = 0; c < action_count; ++c)
        if (c != b) candidates.push_back(best_triple(prefix_min[a], p, b, suffix_min[c], {a, b, c}));
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(), [](const ScoredSequence& x, const ScoredSequence& y) {
    if (x.score != y.score) return x.score > y.score;
    return ranks_before_in_class_order(x, y);
  });
  candidates.resize(std::min(count, candidates.size()));
  return candidates;
}

}  // namespace actseq::predictor
