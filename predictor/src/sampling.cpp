// Weighted random sampling with replacement, reproducible across platforms (see sampling.hpp).
#include "actseq/predictor/sampling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "actseq/core/error.hpp"

namespace actseq::predictor {

std::vector<std::size_t> weighted_sample_order(std::span<const double> weights, std::size_t count, std::uint64_t seed) {
  std::vector<double> cumulative;
  cumulative.reserve(weights.size());
  double total = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || weights[i] < 0)
      throw ConfigError(fmt::format("sampling weight {} of position {} must be finite and >= 0", weights[i], i));
    total += weights[i];
    cumulative.push_back(total);
  }
  if (count == 0) return {};
  if (!(total > 0) || !std::isfinite(total))
    throw ConfigError(
        fmt::format("sampling weights of {} positions sum to {}: nothing to draw", weights.size(), total));

  std::mt19937_64 engine(seed);
  std::vector<std::size_t> order;
  order.reserve(count);
  const auto last = cumulative.size() - 1;
  for (std::size_t k = 0; k < count; ++k) {
    const double u = static_cast<double>(engine() >> 11) * 0x1.0p-53;  // 53 random bits: exact in a double
    const double target = u * total;
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
    // u * total can round up to total itself: the last position with a positive weight takes it.
    std::size_t position = it == cumulative.end() ? last : static_cast<std::size_t>(it - cumulative.begin());
    while (weights[position] == 0) --position;
    order.push_back(position);
  }
  return order;
}

}  // namespace actseq::predictor
