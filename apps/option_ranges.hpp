// Limits of the numeric command-line options, shared by every command (README "Command line" lists them).
#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"

namespace actseq::cli {

inline constexpr unsigned kMaxThreads = 1024;  // as core's parallel_for accepts; 0 = all cores
inline constexpr unsigned kMaxJobs = 64;       // simulation processes at once
// Seeds are 32-bit: SUMO takes an int seed, and seed + run (a build's runs) never wraps around in 64 bits.
inline constexpr std::uint64_t kMaxSeed = 4294967295ULL;
inline constexpr double kMaxDurationS = 86400.0;  // one simulated day
inline constexpr std::size_t kMaxStrideSteps = 1000;

// CLI11 range checks, spelled once.
inline CLI::Range threads_range() { return CLI::Range(0U, kMaxThreads); }
inline CLI::Range jobs_range() { return CLI::Range(1U, kMaxJobs); }
inline CLI::Range seed_range() { return CLI::Range(std::uint64_t{0}, kMaxSeed); }

// ConfigError when a list of seeds names one seed twice (its windows would count twice).
inline void reject_duplicate_seeds(const std::vector<std::uint64_t>& seeds, const std::string& option) {
  std::set<std::uint64_t> seen;
  for (const std::uint64_t seed : seeds)
    if (!seen.insert(seed).second)
      throw ConfigError(fmt::format("{}: seed {} is listed twice (each seed is one simulation)", option, seed));
}

}  // namespace actseq::cli
