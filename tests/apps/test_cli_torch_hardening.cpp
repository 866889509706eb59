// Hardening of actseq-torch (#24). Class 3, training's files agree after any failure: one epoch's checkpoint.pt,
// weights.pt, log.csv, curves.png and model.json are committed as one set (core/file_set.hpp), so a kill or a full
// disk while they are written leaves the previous epoch's set or a journal that --resume finishes, and the resumed
// run ends with the weights of a run never interrupted. --resume refuses another --labels or --threads by name.
// Kills and the full disk are injected with ACTSEQ_FAULT_POINT at known points of the commit. Class 5: under
// ulimit -v predict and train fail in seconds with exit 8 instead of OpenBLAS retrying a buffer forever.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "actseq/map/readers.hpp"
#include "actseq/test/map_builders.hpp"
#include "actseq/test/prediction_samples.hpp"
#include "actseq/test/tiny_model.hpp"
#include "cli_runner.hpp"

namespace actseq::test {
namespace {

namespace fs = std::filesystem;
using data::Action;

// Two epochs of 16 samples: about a second each.
const std::string kTinyConfig = test::tiny_model_config(
    R"({"batch_size": 8, "epochs": 2, "epoch_samples": 16, "learning_rate": 0.001, "loader_workers": 1})");

class CliTorchHardening : public ::testing::Test {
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
    std::ofstream(dir_ / "tiny.json") << kTinyConfig;
  }
  std::string at(const std::string& name) const { return "'" + (dir_ / name).string() + "'"; }
  // train with the test's data and config; `extra` options after them, `env` before the command.
  CliResult train(const std::string& out, const std::string& extra, const std::string& env = "") const {
    return run_actseq_with_env(env, "train --data " + at("corridor") + " --config " + at("tiny.json") + " --out " +
                                        at(out) + " --seed 5 " + extra);
  }
  static CliResult run_actseq_with_env(const std::string& env, const std::string& arguments) {
    if (env.empty()) return run_actseq(arguments);
    ::setenv("ACTSEQ_FAULT_POINT", env.c_str(), 1);
    CliResult r = run_actseq(arguments);
    ::unsetenv("ACTSEQ_FAULT_POINT");
    return r;
  }
  std::size_t log_rows(const std::string& model) const {
    std::ifstream in(dir_ / model / "log.csv");
    std::size_t rows = 0;
    for (std::string line; std::getline(in, line);) ++rows;
    return rows == 0 ? 0 : rows - 1;  // the header
  }
  bool has_temporaries(const std::string& model) const {
    for (const auto& entry : fs::directory_iterator(dir_ / model)) {
      if (entry.path().filename().string().find(".tmp.") != std::string::npos) return true;
    }
    return false;
  }
  ScratchDir dir_{"cli_training_commit"};
};

TEST_F(CliTorchHardening, AKillAnywhereInAnEpochsCommitResumesToTheUninterruptedWeights) {
  ASSERT_EQ(train("whole", "--threads 1").exit_code, 0);
  const std::string whole_weights = slurp(dir_ / "whole/weights.pt");
  for (const std::string point : {"file-set:staged", "file-set:renaming"}) {
    SCOPED_TRACE(point);
    const std::string model = point.substr(9);
    ASSERT_EQ(train(model, "--threads 1 --epochs 1").exit_code, 0);
    const std::string epoch1_weights = slurp(dir_ / model / "weights.pt");
    const CliResult killed = train(model, "--threads 1 --resume", point);
    EXPECT_EQ(killed.exit_code, 128 + 9) << "killed by SIGKILL (the shell's status): " << killed.err;
    if (point == "file-set:staged") {
      // Killed before the journal: epoch 1's set, whole and still a model (predict reads it).
      EXPECT_EQ(slurp(dir_ / model / "weights.pt"), epoch1_weights);
      EXPECT_EQ(log_rows(model), 1U);
      EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / model / "model.json"))["epochs_done"], 1);
      EXPECT_FALSE(fs::exists(dir_ / model / ".epoch-commit"));
    } else {
      EXPECT_TRUE(fs::exists(dir_ / model / ".epoch-commit"));  // the journal --resume finishes
    }
    const CliResult resumed = train(model, "--threads 1 --resume");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_EQ(slurp(dir_ / model / "weights.pt"), whole_weights);
    EXPECT_EQ(log_rows(model), 2U);
    EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / model / "model.json"))["epochs_done"], 2);
    EXPECT_FALSE(fs::exists(dir_ / model / ".epoch-commit"));
    EXPECT_FALSE(has_temporaries(model));
  }
}

TEST_F(CliTorchHardening, AFullDiskWhileCommittingKeepsTheLastEpochAndSaysWhy) {
  ASSERT_EQ(train("m", "--threads 1 --epochs 1").exit_code, 0);
  const std::string epoch1_weights = slurp(dir_ / "m/weights.pt");
  const std::string epoch1_record = slurp(dir_ / "m/model.json");
  const CliResult full = train("m", "--threads 1 --resume", "file-set:staged:enospc");
  EXPECT_EQ(full.exit_code, 6) << full.err;
  // Progress lines, then the one error line with the reason.
  ASSERT_FALSE(full.err_lines().empty());
  EXPECT_EQ(full.err_lines().back(),
            "actseq: error: cannot write " + (dir_ / "m/.epoch-commit").string() + ": No space left on device")
      << full.err;
  EXPECT_EQ(slurp(dir_ / "m/weights.pt"), epoch1_weights);
  EXPECT_EQ(slurp(dir_ / "m/model.json"), epoch1_record);
  EXPECT_FALSE(has_temporaries("m"));
  EXPECT_EQ(run_actseq("predict --model " + at("m") + " --data " + at("corridor") +
                       " --split val --no-calibration --threads 1 --out " + at("p.bin"))
                .exit_code,
            0);
}

TEST_F(CliTorchHardening, ResumeRefusesAnotherLabelsOrThreadsByName) {
  ASSERT_EQ(train("m", "--threads 1 --epochs 1").exit_code, 0);
  const CliResult labels = train("m", "--threads 1 --resume --labels sumo");
  EXPECT_EQ(labels.exit_code, 2) << labels.err;
  EXPECT_NE(labels.err.find("was trained with --labels auto, not sumo"), std::string::npos) << labels.err;
  const CliResult threads = train("m", "--threads 2 --resume");
  EXPECT_EQ(threads.exit_code, 2) << threads.err;
  EXPECT_NE(threads.err.find("was trained with --threads 1, not 2"), std::string::npos) << threads.err;
  EXPECT_EQ(log_rows("m"), 1U);  // nothing trained by the refused runs
}

TEST_F(CliTorchHardening, UnderAnAddressSpaceLimitPredictAndTrainFailInSecondsWithExit8) {
  ASSERT_EQ(train("m", "--threads 1 --epochs 1").exit_code, 0);
  const auto limited = [&](const std::string& arguments) {
    const std::string command = "ulimit -v 1000000; exec '" + std::string(ACTSEQ_BINARY) + "' " + arguments + " 2>'" +
                                (dir_ / "err").string() + "' >/dev/null";
    const auto start = std::chrono::steady_clock::now();
    const int status = std::system(command.c_str());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 20.0) << arguments;
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 8) << arguments << ": status " << status;
    const std::string err = slurp(dir_ / "err");
    EXPECT_EQ(err.rfind("actseq: error: out of memory: the address-space limit (ulimit -v 1000000 KB)", 0), 0U) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  };
  limited("predict --model " + at("m") + " --data " + at("corridor") + " --split val --threads 1 --out " + at("p.bin"));
  limited("train --data " + at("corridor") + " --config " + at("tiny.json") + " --out " + at("m2"));
  EXPECT_FALSE(fs::exists(dir_ / "p.bin"));
  EXPECT_FALSE(fs::exists(dir_ / "m2"));
}

}  // namespace
}  // namespace actseq::test
