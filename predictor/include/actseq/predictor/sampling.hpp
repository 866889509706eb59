// The paper's weighted random sampling (sec. "Training"): which samples an epoch draws, with replacement.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace actseq::predictor {

// `count` positions (0 .. weights.size() - 1) drawn with replacement, each with probability weight / sum. The same
// for a seed on every platform and standard library: std::mt19937_64 (fully specified by the standard), its
// top 53 bits as a double u in [0, 1), and the first position whose cumulative weight exceeds u * sum (not
// std::discrete_distribution, whose algorithm is the library's choice). A zero weight is never drawn. Throws
// ConfigError when a weight is negative or not finite, or when count > 0 and no weight is positive.
std::vector<std::size_t> weighted_sample_order(std::span<const double> weights, std::size_t count, std::uint64_t seed);

}  // namespace actseq::predictor
