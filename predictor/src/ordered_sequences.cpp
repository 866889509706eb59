#include "actseq/predictor/ordered_sequences.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "actseq/core/error.hpp"

namespace actseq::predictor {

namespace {

using data::action_count;

// Class-order key of a candidate: a single action sorts before the pairs it begins.
bool ranks_before_in_class_order(const ScoredSequence& a, const ScoredSequence& b) {
  return std::lexicographical_compare(a.actions.begin(), a.actions.end(), b.actions.begin(), b.actions.end());
}

}  // namespace

std::vector<ScoredSequence> most_likely_sequences(std::span<const float> probabilities, std::size_t count) {
  if (probabilities.empty() || probabilities.size() % action_count != 0)
    throw ConfigError(fmt::format("ordered sequences: {} probabilities are not steps x {} classes",
                                  probabilities.size(), action_count));
  if (count == 0) throw ConfigError("ordered sequences: asked for 0 sequences");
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
  candidates.reserve(kOrderedSequenceCandidates);
  for (std::size_t a = 0; a < action_count; ++a) {
    candidates.push_back({{data::all_actions[a]}, prefix_min[a][steps - 1], std::nullopt});
    if (steps < 2) continue;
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
      candidates.push_back({{data::all_actions[a], data::all_actions[b]}, best, best_switch});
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
