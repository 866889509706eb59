#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/eval/metrics.hpp"
#include "actseq/eval/report.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::eval {

using data::Action;

TEST(ConfusionMatrix, PrecisionRecallF1) {
  ConfusionMatrix m;
  m.add(Action::cruise, Action::cruise, 90);
  m.add(Action::change_left, Action::change_left, 8);
  m.add(Action::change_left, Action::cruise, 2);
  m.add(Action::cruise, Action::change_left, 2);
  EXPECT_DOUBLE_EQ(m.accuracy(), 98.0 / 102.0);
  EXPECT_DOUBLE_EQ(*m.precision(Action::change_left), 0.8);
  EXPECT_DOUBLE_EQ(*m.recall(Action::change_left), 0.8);
  EXPECT_DOUBLE_EQ(*m.f1(Action::change_left), 0.8);
  EXPECT_FALSE(m.precision(Action::turn_left));
  EXPECT_FALSE(m.f1(Action::turn_left));
}

TEST(AveragePrecision, PerfectAndWorstRankings) {
  const std::vector<double> scores = {0.9, 0.8, 0.3, 0.1};
  EXPECT_DOUBLE_EQ(*average_precision(scores, std::vector<std::uint8_t>{1, 1, 0, 0}), 1.0);
  EXPECT_DOUBLE_EQ(*average_precision(scores, std::vector<std::uint8_t>{0, 0, 1, 1}), 0.5 * (1.0 / 3) + 0.5 * 0.5);
  EXPECT_FALSE(average_precision(scores, std::vector<std::uint8_t>{0, 0, 0, 0}));
}

// A NaN used to spin the tie loop forever (it never equals itself); now it is refused like any bad input.
TEST(AveragePrecision, RefusesNonFiniteScores) {
  const std::vector<std::uint8_t> labels = {1, 0};
  EXPECT_THROW(average_precision(std::vector<double>{std::numeric_limits<double>::quiet_NaN(), 0.5}, labels),
               actseq::ConfigError);
  EXPECT_THROW(average_precision(std::vector<double>{0.5, std::numeric_limits<double>::infinity()}, labels),
               actseq::ConfigError);
}

TEST(AveragePrecision, MatchesSklearn) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> scores;
  std::vector<std::uint8_t> labels;
  std::string csv;
  for (int i = 0; i < 400; ++i) {
    const bool positive = u(rng) < 0.2;
    // Rounded scores create ties, the case where AP definitions differ.
    const double score = std::round((positive ? 0.3 : 0.0) + u(rng) * 10) / 10.0;
    scores.push_back(score);
    labels.push_back(positive);
    csv += std::to_string(positive) + "," + std::to_string(score) + "\n";
  }
  const test::ScratchDir dir("ap_check");
  write_file_atomically(dir / "ap.csv", csv);
  const std::string cmd = std::string(PYTHON3_EXECUTABLE) +
                          " -c \"import numpy as np; from sklearn.metrics import average_precision_score as ap; "
                          "d=np.loadtxt('" +
                          (dir / "ap.csv").string() +
                          "', delimiter=','); "
                          "print(repr(ap(d[:,0], d[:,1])))\"";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buffer[128] = {};
  ASSERT_NE(fgets(buffer, sizeof buffer, pipe), nullptr) << "sklearn did not answer: " << cmd;
  ASSERT_EQ(pclose(pipe), 0);
  EXPECT_NEAR(*average_precision(scores, labels), std::stod(buffer), 1e-12);
}

TEST(BoundaryErrors, MeasuresStartAndEndShift) {
  using A = Action;
  const std::vector<A> truth = {A::cruise, A::cruise, A::change_left, A::change_left, A::change_left, A::cruise};
  const std::vector<A> pred = {A::cruise, A::change_left, A::change_left, A::change_left, A::cruise, A::cruise};
  BoundaryErrors e;
  add_boundary_errors(truth, pred, A::change_left, e);
  ASSERT_EQ(e.start.size(), 1u);
  EXPECT_EQ(e.start[0], -1);
  EXPECT_EQ(e.end[0], -1);
  BoundaryErrors timed;
  const std::vector<double> times = {0.0, 0.1, 0.2, 0.3, 0.5, 0.6};  // a dropped sample at 0.4
  add_boundary_errors(truth, pred, A::change_left, timed, times);
  EXPECT_NEAR(timed.start[0], -0.1, 1e-12);
  EXPECT_NEAR(timed.end[0], -0.1, 1e-12);
  // A run cut by the end of the sequence has no end boundary to measure.
  BoundaryErrors cut;
  const std::vector<A> truth_cut = {A::cruise, A::change_left, A::change_left};
  add_boundary_errors(truth_cut, truth_cut, A::change_left, cut);
  EXPECT_EQ(cut.start.size(), 1u);
  EXPECT_TRUE(cut.end.empty());
  add_boundary_errors(truth, std::vector<A>(6, A::cruise), A::change_left, e);
  EXPECT_EQ(e.missed, 1u);
  EXPECT_DOUBLE_EQ(*quantile({1, 2, 3, 4}, 0.5), 2.5);
}

TEST(Report, ConfusionCsvAndFigureNumbers) {
  ConfusionMatrix m;
  m.add(Action::turn_left, Action::turn_left, 5);
  m.add(Action::turn_left, Action::cruise, 1);
  const test::ScratchDir dir("report");
  write_confusion_csv(m, dir / "cm.csv");
  const std::string csv = read_file(dir / "cm.csv");
  EXPECT_NE(csv.find("tl,1,5,0,0,0"), std::string::npos);
  // The heat map draws counts() and row_normalised(): the same numbers as the CSV.
  EXPECT_EQ(m.counts()[1][0], 1u);
  EXPECT_EQ(m.counts()[1][1], 5u);
  EXPECT_DOUBLE_EQ(m.row_normalised()[1][1], 5.0 / 6);
  EXPECT_EQ(m.row_normalised()[0], (std::array<double, action_count>{}));  // no cruise truth: an all-zero row
  EXPECT_EQ(markdown_table({"a", "b"}, {{"1", "2"}}), "| a | b |\n| --- | --- |\n| 1 | 2 |\n");
}

}  // namespace actseq::eval
