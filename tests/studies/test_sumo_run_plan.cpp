// The run plan of the SUMO dataset build, without running SUMO: splits, seeds and order of runs, the stop rule and
// --max-runs (sumo_run_plan.hpp).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/studies/sumo_run_plan.hpp"

namespace actseq::studies {
namespace {

const SplitPattern two_one_one{2, 1, 1};  // --split 2,1,1

TEST(SumoRunPlan, SplitCycleTwoOneOneRepeatsTrainTrainValTest) {
  const SumoRunPlan plan(1, 1, two_one_one, 100, 10);
  std::vector<std::string> splits;
  for (std::uint32_t u = 0; u < 10; ++u) splits.push_back(plan.run_of(data::BuildUnit{u}).split);
  EXPECT_EQ(splits, (std::vector<std::string>{"train", "train", "val", "test", "train", "train", "val", "test", "train",
                                              "train"}));
}

TEST(SumoRunPlan, RunRUsesSeedFirstSeedPlusRInEveryScenario) {
  const SumoRunPlan plan(3, 7, two_one_one, 100, 10);
  for (std::uint32_t u = 0; u < 24; ++u) {
    const SumoRun run = plan.run_of(data::BuildUnit{u});
    EXPECT_EQ(run.unit.value(), u);
    EXPECT_EQ(run.scenario, u % 3) << "unit " << u;
    EXPECT_EQ(run.run, u / 3) << "unit " << u;
    EXPECT_EQ(run.seed, 7 + u / 3) << "unit " << u;
    EXPECT_EQ(run.split, two_one_one.split_of_run(u / 3)) << "unit " << u;
  }
}

TEST(SumoRunPlan, ACycleIsOnePatternCycleOfEveryScenarioInUnitOrder) {
  const SumoRunPlan plan(2, 1, two_one_one, 100, 10);
  EXPECT_EQ(plan.units_per_cycle(), 8u);
  const std::vector<SumoRun> runs = plan.runs_of_cycle(1);
  ASSERT_EQ(runs.size(), 8u);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].unit.value(), 8 + i);
    EXPECT_EQ(runs[i].scenario, i % 2);
    EXPECT_EQ(runs[i].run, 4 + i / 2);
  }
  // Each scenario's runs of a cycle: two train, one val, one test.
  std::vector<std::string> scenario1;
  for (const SumoRun& run : runs)
    if (run.scenario == 1) scenario1.push_back(run.split);
  EXPECT_EQ(scenario1, (std::vector<std::string>{"train", "train", "val", "test"}));
  EXPECT_EQ(plan.units_through(1), 16u);
  EXPECT_EQ(plan.runs_per_scenario_before(2), 8u);
}

TEST(SumoRunPlan, BuildStopsAtTheFirstCycleEndWithNTrainSamples) {
  const SumoRunPlan plan(1, 1, two_one_one, 100, 200);
  EXPECT_EQ(plan.after_cycle(199, 50), CycleEnd::next_cycle);
  EXPECT_EQ(plan.after_cycle(200, 50), CycleEnd::complete);
  EXPECT_EQ(plan.after_cycle(250, 0), CycleEnd::complete);  // a resumed build whose earlier cycles reached N
  EXPECT_EQ(plan.after_cycle(150, 0), CycleEnd::no_train_samples);
}

TEST(SumoRunPlan, MaxRunsIsRoundedUpToWholeCycles) {
  const SumoRunPlan plan(3, 1, two_one_one, 5, 10);  // 5 runs per scenario: two cycles of 4
  EXPECT_EQ(plan.max_units(), 24u);
  EXPECT_TRUE(plan.has_cycle(0));
  EXPECT_TRUE(plan.has_cycle(1));
  EXPECT_FALSE(plan.has_cycle(2));

  const SumoRunPlan exact(1, 1, two_one_one, 8, 10);
  EXPECT_TRUE(exact.has_cycle(1));
  EXPECT_FALSE(exact.has_cycle(2));
}

TEST(SumoRunPlan, UnitsAreCappedAtTheShardNameWidth) {
  const SumoRunPlan plan(10, 1, SplitPattern{}, 500000, 10);  // 5 000 000 units asked for
  EXPECT_EQ(plan.max_units(), 999999u);
  EXPECT_EQ(plan.units_per_cycle(), 100u);
  EXPECT_TRUE(plan.has_cycle(9998));   // units 999800 .. 999899
  EXPECT_FALSE(plan.has_cycle(9999));  // units 999900 .. 999999 would pass the cap
}

TEST(SumoRunPlan, SplitPatternNeedsATrainRunAndAtMostAThousandRunsPerCycle) {
  EXPECT_THROW((SplitPattern{0, 1, 1}.validate()), ConfigError);
  EXPECT_THROW((SplitPattern{999, 1, 1}.validate()), ConfigError);
  EXPECT_NO_THROW((SplitPattern{998, 1, 1}.validate()));
}

}  // namespace
}  // namespace actseq::studies
