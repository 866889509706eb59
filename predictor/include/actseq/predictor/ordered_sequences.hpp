// The N most likely ordered sequences of at most two actions from per-step action probabilities (the paper's
// section "N-Most Likely Ordered Sequences", DESIGN.md "Predictor"), or of at most three (beyond the paper: about
// 2 % of SUMO futures are c, tr, c and the like, which a two-action decoder always misses).
//
// A block of one action scores the lowest probability of that action over its steps (inside a block no transition
// happens, so only its weakest step limits it). A pair (a1, a2), a2 != a1, scores
//   max over s in 0 .. steps-2 of  min_{t <= s} p_t(a1) * min_{t > s} p_t(a2),
// the first block holding steps 0 .. s, the second s+1 .. steps-1; a single action a scores min over all steps of
// p_t(a). Repeating the search while suppressing the sequences already found is the same as ranking all
// 5 + 20 candidates by score. A triple (a1, a2, a3), a2 != a1 and a3 != a2 (a3 may be a1: c, tl, c), scores the
// best of its two switches the same way, its middle block holding at least one step; there are 5 x 4 x 4 of them.
// Equal scores are ranked by the fixed class order (data::Action: c, tl, tr, ll, lr),
// comparing first actions, then second ones, a single action before the pairs it begins (and a pair before the
// triples it begins).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "actseq/data/action.hpp"

namespace actseq::predictor {

// The most candidates there are: 5 single actions and 5 x 4 ordered pairs.
inline constexpr std::size_t kOrderedSequenceCandidates =
    data::action_count + data::action_count * (data::action_count - 1);
// With the three-action decoder: the singles and pairs, and 5 x 4 x 4 triples.
inline constexpr std::size_t kOrderedSequenceCandidatesWithTriples =
    kOrderedSequenceCandidates + data::action_count * (data::action_count - 1) * (data::action_count - 1);

// The longest sequence the decoder proposes: the paper's two actions, or three.
inline constexpr std::size_t kPaperSequenceActions = 2;
inline constexpr std::size_t kMaxSequenceActions = 3;

struct ScoredSequence {
  std::vector<data::Action> actions;  // one action, or two or three in order, no action following itself
  double score = 0;
  // Pairs and triples: the first step of the second action (the maximising switch, the earliest of equal ones).
  std::optional<std::size_t> second_action_from_step;
  // Triples: the first step of the third action (of the maximising pair of switches, the earliest of equal ones).
  std::optional<std::size_t> third_action_from_step;
};

// The `count` best sequences, best first (all candidates when there are fewer: one step has only the 5 single
// actions). `probabilities` holds steps x 5 values, step-major in the class order (the predictions file's layout).
// `max_actions` is 2 (the paper) or 3 (triples also compete; fewer than 3 steps have none). ConfigError when the
// size is not a positive multiple of 5, a value is not finite, count is 0, or max_actions is not 1, 2 or 3.
std::vector<ScoredSequence> most_likely_sequences(std::span<const float> probabilities, std::size_t count,
                                                  std::size_t max_actions = kPaperSequenceActions);

}  // namespace actseq::predictor
