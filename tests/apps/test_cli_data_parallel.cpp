// actseq train over several processes (#23): two ranks over Gloo end with the weights of one process training on the
// same global batches (within 1e-5) when the config has neither dropout nor BatchNorm, whose per-rank draws and batch
// statistics differ from one process's; rank 0 alone writes the model folder; a resumed two-process run ends with
// the weights of an uninterrupted one; a resume with another world size and a world size that does not divide the
// batch are refused. Also the world from the options and the Slurm environment, and each rank's share of a batch.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <torch/torch.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/model_files.hpp"
#include "actseq/test/map_builders.hpp"
#include "actseq/test/prediction_samples.hpp"
#include "actseq/test/tiny_model.hpp"
#include "actseq/training/data_parallel.hpp"
#include "cli_runner.hpp"

namespace actseq::test {
namespace {

namespace fs = std::filesystem;
using data::Action;

// 20 samples an epoch in batches of 8: the last global batch (4 samples) is split too. Augmented, so each rank must
// rotate its samples as their positions in the whole order say.
constexpr const char* kTraining =
    R"({"batch_size": 8, "epochs": 2, "epoch_samples": 20, "learning_rate": 0.003, "loader_workers": 1,
        "augment": true, "max_rotation_deg": 5})";
// 17 samples: the last global batch holds one, and rank 0's share of it is empty.
constexpr const char* kOneSampleLast =
    R"({"batch_size": 8, "epochs": 2, "epoch_samples": 17, "learning_rate": 0.003, "loader_workers": 1,
        "augment": true, "max_rotation_deg": 5})";

// The tiny network without dropout and BatchNorm: the configuration whose two-process gradients are one process's.
std::string plain_config() {
  std::string text = tiny_model_config(kOneSampleLast);
  text.insert(text.find("\"hidden\""), R"("dropout": 0, "batch_norm": false, )");
  return text;
}

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

// The largest absolute difference between two weights.pt of the same config.
double max_weight_difference(const fs::path& config, const fs::path& a, const fs::path& b) {
  const predictor::ModelConfig model = predictor::read_model_config(config);
  predictor::ActionNet first(model);
  predictor::ActionNet second(model);
  predictor::load_weights(first, a);
  predictor::load_weights(second, b);
  double worst = 0;
  const auto p = first->parameters();
  const auto q = second->parameters();
  for (std::size_t i = 0; i < p.size(); ++i) worst = std::max(worst, (p[i] - q[i]).abs().max().item<double>());
  return worst;
}

class CliDataParallel : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<data::Sample> train, val;
    for (int i = 0; i < 12; ++i) {
      const bool changes = i % 3 == 0;
      data::Sample s =
          moving_target(i, 20.0 + 9.0 * i, 3.5 * (i % 2), 8.0 + i % 4, changes ? 1.5 : 0.0,
                        changes ? future_with(Action::change_left, 5, 20) : future_with(Action::cruise, 0, 0));
      s.scene = i < 8 ? "train" : "val";
      (i < 8 ? train : val).push_back(std::move(s));
    }
    write_prediction_dataset(dir_ / "corridor", {{"train", train}, {"val", val}},
                             map::format_argoverse1_xml(three_lane_corridor()));
    std::ofstream(dir_ / "plain.json") << plain_config();
    std::ofstream(dir_ / "tiny.json") << tiny_model_config(kTraining);  // dropout 0.5 and BatchNorm
    std::ofstream(dir_ / "odd.json") << tiny_model_config(R"({"batch_size": 9})");
  }
  std::string data_and_config(const std::string& config) const {
    return "train --data " + quoted(dir_ / "corridor") + " --config " + quoted(dir_ / config) + " --seed 3 --threads 1";
  }
  std::string train_arguments(const std::string& config, const std::string& out) const {
    return data_and_config(config) + " --out " + quoted(dir_ / out) + " ";
  }
  // Both ranks at once, each with `per_rank(rank)` appended; their exit codes (stderr in err<rank>.txt).
  std::pair<int, int> train_two(const std::string& config, const std::string& out, const std::string& extra,
                                const std::function<std::string(int)>& per_rank) const {
    std::string command;
    for (int rank = 0; rank < 2; ++rank) {
      const fs::path log = dir_ / ("err" + std::to_string(rank) + ".txt");
      const fs::path code = dir_ / ("rc" + std::to_string(rank) + ".txt");
      // A rank that fails before the rendezvous leaves the other waiting for it: a minute, not half an hour.
      const std::string own = per_rank(rank);  // may name its own --out
      const std::string arguments =
          own.find("--out ") == std::string::npos ? train_arguments(config, out) : data_and_config(config);
      command += "('" + std::string(ACTSEQ_BINARY) + "' " + arguments + " --rendezvous-timeout 60 " + extra + " " +
                 own + " >/dev/null 2>" + quoted(log) + "; echo $? >" + quoted(code) + ") & ";
    }
    command += "wait";
    EXPECT_EQ(std::system(command.c_str()), 0);
    const auto code = [&](int rank) {
      std::ifstream in(dir_ / ("rc" + std::to_string(rank) + ".txt"));
      int value = -1;
      in >> value;
      return value;
    };
    return {code(0), code(1)};
  }
  std::string file_rendezvous(const std::string& name) const {
    return "--world-size 2 --rendezvous 'file://" + (dir_ / name).string() + "'";
  }
  std::string err(int rank) const { return slurp(dir_ / ("err" + std::to_string(rank) + ".txt")); }
  ScratchDir dir_{"cli_data_parallel"};
};

TEST_F(CliDataParallel, TwoProcessesEndWithTheWeightsOfOneOnTheSameGlobalBatches) {
  const CliResult one = run_actseq(train_arguments("plain.json", "one"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  // Rank 1 names another --out: it must write nothing there (rank 0 alone writes the folder).
  const auto [rc0, rc1] = train_two("plain.json", "two", file_rendezvous("store"), [&](int rank) {
    return "--rank " + std::to_string(rank) + " --out " + quoted(dir_ / (rank == 0 ? "two" : "rank1"));
  });
  ASSERT_EQ(rc0, 0) << err(0);
  ASSERT_EQ(rc1, 0) << err(1);
  EXPECT_FALSE(fs::exists(dir_ / "rank1"));
  const double difference =
      max_weight_difference(dir_ / "plain.json", dir_ / "one/weights.pt", dir_ / "two/weights.pt");
  EXPECT_LT(difference, 1e-5);
  std::ifstream record(dir_ / "two/model.json");
  const std::string text((std::istreambuf_iterator<char>(record)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"world_size\": 2"), std::string::npos) << text;
  EXPECT_EQ(slurp(dir_ / "one/model.json").find("world_size"), std::string::npos);
}

TEST_F(CliDataParallel, AResumedTwoProcessRunEndsWithTheUninterruptedWeightsOverTcp) {
  // Dropout and BatchNorm on: each (epoch, rank) draws its own masks, so the resumed epoch repeats them exactly.
  const auto tcp = [](int port) {
    return [port](int rank) {
      return "--world-size 2 --rank " + std::to_string(rank) + " --master-addr 127.0.0.1 --master-port " +
             std::to_string(port);
    };
  };
  auto [a0, a1] = train_two("tiny.json", "whole", "", tcp(29731));
  ASSERT_EQ(a0, 0) << err(0);
  ASSERT_EQ(a1, 0) << err(1);
  auto [b0, b1] = train_two("tiny.json", "parts", "--epochs 1", tcp(29732));
  ASSERT_EQ(b0, 0) << err(0);
  ASSERT_EQ(b1, 0) << err(1);
  EXPECT_NE(slurp(dir_ / "parts/weights.pt"), slurp(dir_ / "whole/weights.pt"));
  auto [c0, c1] = train_two("tiny.json", "parts", "--resume", tcp(29733));
  ASSERT_EQ(c0, 0) << err(0);
  ASSERT_EQ(c1, 0) << err(1);
  EXPECT_EQ(slurp(dir_ / "parts/weights.pt"), slurp(dir_ / "whole/weights.pt"));

  // One process may not continue it: its masks and BatchNorm statistics would be another run's.
  const CliResult alone = run_actseq(train_arguments("tiny.json", "parts") + " --resume --epochs 3");
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_NE(alone.err.find("was trained over 2 process(es), not 1"), std::string::npos) << alone.err;
}

TEST_F(CliDataParallel, AWorldSizeThatDoesNotDivideTheBatchIsRefusedOnEveryRank) {
  const auto [rc0, rc1] = train_two(
      "odd.json", "odd", "", [&](int rank) { return file_rendezvous("store3") + " --rank " + std::to_string(rank); });
  EXPECT_EQ(rc0, 2);
  EXPECT_EQ(rc1, 2);
  EXPECT_NE(err(0).find("the world size 2 must divide training.batch_size (9)"), std::string::npos) << err(0);
  EXPECT_FALSE(fs::exists(dir_ / "odd/config.json"));
}

TEST(DataParallelWorld, ComesFromTheOptionsOrTheSlurmEnvironment) {
  std::map<std::string, std::string> variables{
      {"SLURM_PROCID", "3"}, {"SLURM_NTASKS", "4"}, {"MASTER_ADDR", "node7"}, {"MASTER_PORT", "12345"}};
  const training::Environment environment = [&](const std::string& name) -> std::optional<std::string> {
    const auto it = variables.find(name);
    if (it == variables.end()) return std::nullopt;
    return it->second;
  };
  training::LaunchOptions launch;
  EXPECT_EQ(training::resolve_world(launch, environment).size, 1U);  // no --slurm: a plain run under srun too
  launch.slurm = true;
  predictor::WorldSpec world = training::resolve_world(launch, environment);
  EXPECT_EQ(world.rank, 3U);
  EXPECT_EQ(world.size, 4U);
  EXPECT_EQ(world.rendezvous, "tcp://node7:12345");
  launch.master_port = 2000;
  EXPECT_EQ(training::resolve_world(launch, environment).rendezvous, "tcp://node7:2000");

  variables.erase("MASTER_ADDR");
  EXPECT_THROW(training::resolve_world(launch, environment), ConfigError);
  launch.rendezvous = "file:///shared/run.store";
  EXPECT_EQ(training::resolve_world(launch, environment).rendezvous, "file:///shared/run.store");
  variables["SLURM_PROCID"] = "4";  // not below SLURM_NTASKS
  EXPECT_THROW(training::resolve_world(launch, environment), ConfigError);

  training::LaunchOptions by_hand;
  by_hand.rank = 1;
  by_hand.world_size = 2;
  by_hand.rendezvous = "udp://x:1";
  EXPECT_THROW(training::resolve_world(by_hand, environment), ConfigError);
  by_hand.rendezvous = "tcp://10.0.0.1:0";
  EXPECT_THROW(training::resolve_world(by_hand, environment), ConfigError);
  by_hand.rendezvous = "tcp://[fe80::1]:29500";
  EXPECT_EQ(predictor::parse_rendezvous(by_hand.rendezvous).host, "fe80::1");
  EXPECT_EQ(training::resolve_world(by_hand, environment).rank, 1U);
}

TEST(DataParallelShare, EachRankTakesItsPartOfEveryGlobalBatch) {
  // 20 entries in batches of 8 over 2 ranks: rank 0 gets 0-3, 8-11, 16-17; rank 1 4-7, 12-15, 18-19.
  EXPECT_EQ(training::rank_share(20, 8, 0, 2), (std::vector<std::size_t>{0, 1, 2, 3, 8, 9, 10, 11, 16, 17}));
  EXPECT_EQ(training::rank_share(20, 8, 1, 2), (std::vector<std::size_t>{4, 5, 6, 7, 12, 13, 14, 15, 18, 19}));
  // A last batch of 3 over 4 ranks: parts of 0, 1, 1, 1 (rank 0 then only joins the last step's sums).
  EXPECT_EQ(training::rank_share(11, 8, 0, 4), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(training::rank_share(11, 8, 1, 4), (std::vector<std::size_t>{2, 3, 8}));
  EXPECT_EQ(training::rank_share(11, 8, 3, 4), (std::vector<std::size_t>{6, 7, 10}));
  predictor::ModelConfig config;
  config.training.batch_size = 64;
  config.training.epoch_samples = 191841;  // paper.json's: the last batch of one sample is split too
  EXPECT_NO_THROW(training::check_world_divides(config, 16));
  EXPECT_THROW(training::check_world_divides(config, 3), ConfigError);
}

}  // namespace
}  // namespace actseq::test
