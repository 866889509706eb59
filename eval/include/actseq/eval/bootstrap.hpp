// Spread of the headline prediction scores over vehicles (beyond the paper): resample the vehicles of a split with
// replacement and recompute mAP, per-class AP and top-1 on each resample. The samples of one vehicle are windows a
// few tenths of a second apart, so they are far from independent; resampling single samples would make intervals
// that are too narrow. Data only (no model, no decoder): probabilities, labels and each sample's outcome.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "actseq/eval/prediction_metrics.hpp"

namespace actseq::eval {

struct BootstrapOptions {
  std::size_t resamples = 1000;
  std::uint64_t seed = 1;
  double confidence = 0.95;  // the interval holds this share of the resampled values (percentile interval)
  void validate() const;     // ConfigError unless resamples >= 2 and 0 < confidence < 1
};

struct Interval {
  double low = 0;
  double high = 0;
};

// One sample's ordered-sequence outcome, for the top-1 spread.
struct SequenceOutcomeFlags {
  bool scored = false;    // false: the sample has no ordered truth (hand-made truth covers a subset)
  bool top1_hit = false;  // the decoder's first sequence is the truth
  bool maneuver = false;  // the truth is not plain cruise
};

struct BootstrapSpread {
  std::size_t resamples = 0;
  std::size_t groups = 0;  // vehicles
  double confidence = 0.95;
  std::optional<Interval> mean_ap;                       // nullopt when no resample had a class with positives
  std::array<std::optional<Interval>, action_count> ap;  // over the resamples where the class occurs
  std::optional<Interval> top1;                          // nullopt when no sample is scored
  std::optional<Interval> maneuver_top1;                 // nullopt when no scored sample has a maneuver
};

// `group_of_sample[i]` is the vehicle of sample i (ids 0 .. groups - 1, every id used), `outcomes[i]` its sequence
// outcome; probabilities and truth as for score_steps. The resample with every vehicle once reproduces score_steps'
// AP exactly (same tie handling). Deterministic for a seed with one standard library (the draw uses
// std::uniform_int_distribution, whose mapping differs between libstdc++ and libc++). ConfigError when sizes disagree
// or an id is out of range.
BootstrapSpread bootstrap_by_group(const ProbabilityRows& probabilities, std::span<const Action> truth,
                                   std::span<const std::uint32_t> group_of_sample,
                                   std::span<const SequenceOutcomeFlags> outcomes, const BootstrapOptions& options);

// Per-class AP and mean AP with each sample counted `weight_of_sample[i]` times (the resampling's inner step; public so
// a test can compare it to score_steps). Classes without a weighted positive have no AP.
struct WeightedAp {
  std::array<std::optional<double>, action_count> ap;
  std::optional<double> mean_ap;
};
class WeightedApScorer {
 public:
  WeightedApScorer(const ProbabilityRows& probabilities, std::span<const Action> truth);
  WeightedAp score(std::span<const std::uint32_t> weight_of_sample) const;
  std::size_t samples() const { return samples_; }

 private:
  struct ClassOrder {
    std::vector<std::uint32_t> sample;         // the sample of each (sample, step) pair, by descending score
    std::vector<std::uint8_t> positive;        // its truth, same order
    std::vector<std::uint8_t> ends_tie_group;  // 1 where the next pair has another score (or at the end)
  };
  std::size_t samples_ = 0;
  std::array<ClassOrder, action_count> classes_;
};

}  // namespace actseq::eval
