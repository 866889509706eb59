#include "actseq/studies/sumo_run_plan.hpp"

#include <algorithm>

#include "actseq/core/error.hpp"

namespace actseq::studies {

SumoRunPlan::SumoRunPlan(std::size_t scenario_count, std::uint64_t first_seed, SplitPattern split,
                         std::uint32_t max_runs, std::uint64_t train_samples)
    : scenario_count_(scenario_count),
      first_seed_(first_seed),
      split_(split),
      train_samples_(train_samples),
      units_per_cycle_(split.cycle() * static_cast<std::uint32_t>(scenario_count)) {
  const std::uint64_t cycles = (max_runs + split_.cycle() - 1) / split_.cycle();
  max_units_ = static_cast<std::uint32_t>(std::min<std::uint64_t>(cycles * units_per_cycle_, 999999));
}

SumoRun SumoRunPlan::run_of(data::BuildUnit unit) const {
  SumoRun run;
  run.unit = unit;
  run.scenario = unit.value() % scenario_count_;
  run.run = unit.value() / scenario_count_;
  run.seed = first_seed_ + run.run;
  run.split = split_.split_of_run(run.run);
  return run;
}

bool SumoRunPlan::has_cycle(std::uint32_t cycle) const { return units_through(cycle) <= max_units_; }

std::vector<SumoRun> SumoRunPlan::runs_of_cycle(std::uint32_t cycle) const {
  std::vector<SumoRun> runs;
  const std::uint32_t first = cycle * units_per_cycle_;
  for (std::uint32_t u = first; u < first + units_per_cycle_; ++u) runs.push_back(run_of(data::BuildUnit{u}));
  return runs;
}

CycleEnd SumoRunPlan::after_cycle(std::uint64_t train_total, std::uint64_t cycle_train) const {
  if (train_total >= train_samples_) return CycleEnd::complete;
  return cycle_train == 0 ? CycleEnd::no_train_samples : CycleEnd::next_cycle;
}

}  // namespace actseq::studies
