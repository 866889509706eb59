// The run plan of a SUMO dataset build: which simulation runs exist, in which order they are built, and when the
// build stops. Pure arithmetic on the options, no I/O, so the plan can be tested without SUMO.
//
// Units: unit u is run u / S of scenario u % S (S scenarios); run r uses seed `first_seed + r` and the split of r in
// the pattern cycle. A cycle is one pattern cycle of every scenario (S * pattern length units); the build stops at
// the end of the first cycle whose train samples, summed over all cycles so far, reach N.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/pipeline/dataset_build.hpp"

namespace actseq::studies {

// Runs per split in one repeating cycle (the pattern every split-by-unit build shares).
using SplitPattern = pipeline::SplitPattern;

// Where a unit's run comes from.
struct SumoRun {
  data::BuildUnit unit;
  std::size_t scenario = 0;  // index into the build's scenario list
  std::uint64_t run = 0;     // run index within its scenario
  std::uint64_t seed = 0;
  std::string split;
};

// What the build does after a cycle's runs are labeled.
enum class CycleEnd {
  complete,          // N train samples reached: the dataset is units 0 .. units_through(k) - 1
  next_cycle,        // build the next cycle
  no_train_samples,  // this cycle added no train sample: the build would never reach N
};

class SumoRunPlan {
 public:
  // max_runs: per scenario, rounded up to whole cycles (at most 999999 units in all, the shard name's width).
  SumoRunPlan(std::size_t scenario_count, std::uint64_t first_seed, SplitPattern split, std::uint32_t max_runs,
              std::uint64_t train_samples);

  std::size_t scenario_count() const { return scenario_count_; }
  std::uint32_t units_per_cycle() const { return units_per_cycle_; }
  std::uint32_t max_units() const { return max_units_; }  // the stage's unit count: every unit max-runs allows

  SumoRun run_of(data::BuildUnit unit) const;
  bool has_cycle(std::uint32_t cycle) const;                      // false: cycle k lies beyond --max-runs
  std::vector<SumoRun> runs_of_cycle(std::uint32_t cycle) const;  // in unit order
  std::uint32_t units_through(std::uint32_t cycle) const { return (cycle + 1) * units_per_cycle_; }
  std::uint64_t runs_per_scenario_before(std::uint32_t cycle) const {
    return static_cast<std::uint64_t>(cycle) * split_.cycle();
  }

  // train_total: train samples of cycles 0 .. k; cycle_train: those of cycle k alone.
  CycleEnd after_cycle(std::uint64_t train_total, std::uint64_t cycle_train) const;

 private:
  std::size_t scenario_count_;
  std::uint64_t first_seed_;
  SplitPattern split_;
  std::uint64_t train_samples_;
  std::uint32_t units_per_cycle_;
  std::uint32_t max_units_;
};

}  // namespace actseq::studies
