// Scores of predicted probabilities and ordered sequences: hand examples, and scikit-learn cross-checks of the
// precision-recall curve and the calibration bins.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/eval/prediction_metrics.hpp"
#include "actseq/eval/prediction_report.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::eval {
namespace {

using data::Action;
using A = Action;

// Runs a Python snippet (Debian's python3 with numpy and sklearn) and returns what it prints.
std::string python(const std::string& code) {
  const std::string cmd = std::string(PYTHON3_EXECUTABLE) + " -c \"" + code + "\"";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return "";
  std::string out;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe)) out += buffer;
  if (pclose(pipe) != 0) ADD_FAILURE() << "python failed: " << cmd;
  return out;
}

std::vector<double> numbers(const std::string& text) {
  std::istringstream in(text);
  std::vector<double> out;
  for (double v; in >> v;) out.push_back(v);
  return out;
}

// Two samples of two steps; rows (c, tl, tr, ll, lr).
//   sample 0: truth c, ll      p(c) = 0.7, 0.4   p(ll) = 0.2, 0.5
//   sample 1: truth c, c       p(c) = 0.9, 0.6   p(ll) = 0.0, 0.3
TEST(ScoreSteps, ApPerClassAndAMeanOverTheClassesThatOccur) {
  const std::vector<float> p = {0.7f, 0.05f, 0.05f, 0.2f, 0.0f, 0.4f, 0.05f, 0.05f, 0.5f, 0.0f,
                                0.9f, 0.05f, 0.05f, 0.0f, 0.0f, 0.6f, 0.05f, 0.05f, 0.3f, 0.0f};
  const std::vector<Action> truth = {A::cruise, A::change_left, A::cruise, A::cruise};
  const StepMetrics m = score_steps({p, 2}, truth);
  EXPECT_EQ(m.pairs, 4u);
  // c: scores 0.9 (+), 0.7 (+), 0.6 (+), 0.4 (-): AP 1. ll: 0.5 (+) first: AP 1.
  EXPECT_DOUBLE_EQ(*m.classes[0].ap, 1.0);
  EXPECT_DOUBLE_EQ(*m.classes[3].ap, 1.0);
  EXPECT_EQ(m.classes[3].positives, 1u);
  // tl, tr, lr never occur: no AP, and the mean is over c and ll only.
  EXPECT_FALSE(m.classes[1].ap);
  EXPECT_FALSE(m.classes[4].ap);
  EXPECT_EQ(m.ap_classes, 2u);
  EXPECT_DOUBLE_EQ(*m.mean_ap, 1.0);
  EXPECT_THROW(score_steps({p, 2}, std::vector<Action>(3, A::cruise)), ConfigError);
}

TEST(ScoreSteps, CalibrationBinsAndExpectedCalibrationError) {
  // Class c only matters here: four steps at 0.05 (one true), four at 0.85 (all true).
  std::vector<float> p;
  std::vector<Action> truth;
  for (int i = 0; i < 8; ++i) {
    const float pc = i < 4 ? 0.05f : 0.85f;
    p.insert(p.end(), {pc, 1 - pc, 0.0f, 0.0f, 0.0f});
    truth.push_back(i == 0 || i >= 4 ? A::cruise : A::turn_left);
  }
  const StepMetrics m = score_steps({p, 1}, truth);
  const ClassScores& c = m.classes[0];
  ASSERT_EQ(c.calibration.size(), kCalibrationBins);
  EXPECT_EQ(c.calibration[0].count, 4u);
  EXPECT_NEAR(c.calibration[0].mean_predicted, 0.05, 1e-7);
  EXPECT_DOUBLE_EQ(c.calibration[0].observed_share, 0.25);
  EXPECT_EQ(c.calibration[8].count, 4u);
  EXPECT_DOUBLE_EQ(c.calibration[8].observed_share, 1.0);
  // ECE = 0.5 x |0.25 - 0.05| + 0.5 x |1 - 0.85| = 0.175
  EXPECT_NEAR(c.ece, 0.175, 1e-7);
}

TEST(PrecisionRecallCurve, MatchesSklearn) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> scores;
  std::vector<std::uint8_t> labels;
  std::string csv;
  for (int i = 0; i < 300; ++i) {
    const bool positive = u(rng) < 0.3;
    const double score = std::round((positive ? 0.25 : 0.0) + u(rng) * 20) / 20.0;  // ties
    scores.push_back(score);
    labels.push_back(positive);
    csv += std::to_string(positive) + "," + std::to_string(score) + "\n";
  }
  const test::ScratchDir dir("pr_check");
  write_file_atomically(dir / "pr.csv", csv);
  // sklearn returns increasing thresholds with precision/recall, plus a final (precision 1, recall 0) point.
  const std::string out = python(
      "import numpy as np; from sklearn.metrics import precision_recall_curve as prc; "
      "d=np.loadtxt('" +
      (dir / "pr.csv").string() +
      "', delimiter=','); p,r,t=prc(d[:,0], d[:,1]); "
      "print(' '.join(repr(float(v)) for v in np.concatenate([t[::-1], p[:-1][::-1], r[:-1][::-1]])))");
  const std::vector<double> expected = numbers(out);
  const std::vector<PrCurvePoint> curve = precision_recall_curve(scores, labels);
  ASSERT_EQ(expected.size(), 3 * curve.size()) << out;
  const std::size_t n = curve.size();
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(curve[i].threshold, expected[i], 1e-12);
    EXPECT_NEAR(curve[i].precision, expected[n + i], 1e-12) << i;
    EXPECT_NEAR(curve[i].recall, expected[2 * n + i], 1e-12) << i;
  }
}

TEST(Calibration, BinsMatchSklearnsCalibrationCurve) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<float> p;
  std::vector<Action> truth;
  std::string csv;
  for (int i = 0; i < 500; ++i) {
    float pc = static_cast<float>(u(rng));
    if (std::abs(pc * 10 - std::round(pc * 10)) < 1e-3) pc += 0.003f;  // bin edges: libraries may differ there
    p.insert(p.end(), {pc, 1 - pc, 0.0f, 0.0f, 0.0f});
    const bool positive = u(rng) < pc * pc;  // over-confident on purpose
    truth.push_back(positive ? A::cruise : A::turn_left);
    csv += fmt::format("{},{:.9g}\n", positive ? 1 : 0, static_cast<double>(pc));
  }
  const test::ScratchDir dir("calibration_check");
  write_file_atomically(dir / "cal.csv", csv);
  const std::string out = python(
      "import numpy as np; from sklearn.calibration import calibration_curve as cc; "
      "d=np.loadtxt('" +
      (dir / "cal.csv").string() +
      "', delimiter=','); t,m=cc(d[:,0], d[:,1], n_bins=10, strategy='uniform'); "
      "print(' '.join(repr(float(v)) for v in np.concatenate([t, m])))");
  const std::vector<double> expected = numbers(out);
  const StepMetrics m = score_steps({p, 1}, truth);
  std::vector<double> observed, predicted;
  for (const CalibrationBin& b : m.classes[0].calibration)
    if (b.count > 0) {
      observed.push_back(b.observed_share);
      predicted.push_back(b.mean_predicted);
    }
  ASSERT_EQ(expected.size(), 2 * observed.size()) << out;
  for (std::size_t i = 0; i < observed.size(); ++i) {
    EXPECT_NEAR(observed[i], expected[i], 1e-12);
    EXPECT_NEAR(predicted[i], expected[observed.size() + i], 1e-6);  // the float32 probabilities
  }
}

TEST(ScoreSequences, TopNPerSequenceAndLongTruthIsAMiss) {
  const std::vector<ActionSequence> truth = {
      {A::cruise}, {A::cruise, A::change_left}, {A::cruise, A::change_left, A::cruise}, {A::turn_left}, {A::cruise}};
  const std::vector<std::vector<ActionSequence>> ranked = {
      {{A::cruise}, {A::turn_left}, {A::turn_right}},                           // top-1 hit
      {{A::cruise}, {A::cruise, A::change_left}, {A::change_left}},             // top-2 hit
      {{A::cruise}, {A::cruise, A::change_left}, {A::change_left, A::cruise}},  // > 2 actions: miss
      {{A::cruise}},                                                            // only one: miss
      {{A::turn_right}, {A::change_right}, {A::cruise}}};                       // top-3 hit
  const SequenceMetrics m = score_sequences(truth, ranked);
  EXPECT_EQ(m.total.count, 5u);
  EXPECT_EQ(m.total.hits, (std::array<std::uint64_t, 3>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(m.total.accuracy(3), 0.6);
  EXPECT_EQ(m.per_sequence.at("c").count, 2u);
  EXPECT_DOUBLE_EQ(m.per_sequence.at("c").accuracy(1), 0.5);
  EXPECT_DOUBLE_EQ(m.per_sequence.at("c,ll").accuracy(1), 0.0);
  EXPECT_DOUBLE_EQ(m.per_sequence.at("c,ll").accuracy(2), 1.0);
  EXPECT_DOUBLE_EQ(m.per_sequence.at("c,ll,c").accuracy(3), 0.0);
  // Table III: c (2) first, then the single samples by name.
  const auto table = m.table(1);
  ASSERT_EQ(table.size(), 4u);
  EXPECT_EQ(table[0].first, "c");
  EXPECT_EQ(table[1].first, "c,ll");
  EXPECT_EQ(m.table(2).size(), 1u);

  // Confusion: labels by truth count (c 2, then c,ll / c,ll,c / tl with 1, by predictions: c,ll 0 ... names), then
  // predicted-only labels (tr).
  EXPECT_EQ(m.top1.labels.front(), "c");
  EXPECT_EQ(m.top1.labels.back(), "tr");
  const auto at = [&](const SequenceConfusion& cm, const std::string& t, const std::string& p) {
    const auto index = [&](const std::string& l) {
      return static_cast<std::size_t>(std::find(cm.labels.begin(), cm.labels.end(), l) - cm.labels.begin());
    };
    return cm.counts[index(t)][index(p)];
  };
  EXPECT_EQ(at(m.top1, "c", "c"), 1u);
  EXPECT_EQ(at(m.top1, "c", "tr"), 1u);
  EXPECT_EQ(at(m.top1, "tl", "c"), 1u);
  EXPECT_EQ(at(m.top2, "c,ll", "c,ll"), 1u);
  EXPECT_EQ(at(m.top2, "c,ll", "c"), 1u);
  EXPECT_EQ(at(m.top2, "tl", "c"), 1u);  // it had only one prediction
  EXPECT_THROW(score_sequences(truth, std::span(ranked).first(2)), ConfigError);
}

StepMetrics cruise_heavy_metrics() {
  std::vector<float> p;
  std::vector<Action> truth;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 1);
  for (int i = 0; i < 200; ++i) {
    const float pc = u(rng);
    p.insert(p.end(), {pc, (1 - pc) / 2, 0.0f, (1 - pc) / 2, 0.0f});
    truth.push_back(u(rng) < pc ? A::cruise : (i % 2 ? A::turn_left : A::change_left));
  }
  return score_steps({p, 10}, truth);
}

TEST(PredictionReport, CsvFilesAndTablesAreWritten) {
  const StepMetrics m = cruise_heavy_metrics();
  const test::ScratchDir dir("prediction_report");
  write_pr_curves_csv(m, dir / "pr.csv");
  write_calibration_csv(m, dir / "rel.csv");
  const std::string pr = read_file(dir / "pr.csv");
  EXPECT_EQ(pr.rfind("class,threshold,precision,recall\nc,", 0), 0u);
  EXPECT_EQ(pr.find("\ntr,"), std::string::npos);  // tr never occurs: no curve
  EXPECT_NE(read_file(dir / "rel.csv").find("\nll,0.9,1,"), std::string::npos);

  const std::vector<ActionSequence> seq_truth(12, ActionSequence{A::cruise});
  const std::vector<std::vector<ActionSequence>> ranked(12, {{A::cruise}, {A::turn_left}});
  const SequenceMetrics s = score_sequences(seq_truth, ranked);
  write_sequence_confusion_csv(s.top2, dir / "cm.csv");
  EXPECT_EQ(read_file(dir / "cm.csv"), "truth\\predicted,samples,\"c\",\"tl\"\n\"c\",12,12,12\n\"tl\",0,0,0\n");
  EXPECT_EQ(sequence_table_markdown(s),
            "| Sequence | Samples | Top1 | Top2 | Top3 |\n| --- | --- | --- | --- | --- |\n"
            "| total | 12 | 100.0 | 100.0 | 100.0 |\n| c | 12 | 100.0 | 100.0 | 100.0 |\n");
  const std::string ap = ap_table_markdown({{"knn-9", &m}});
  EXPECT_NE(ap.find("| knn-9 | "), std::string::npos);
  EXPECT_NE(ap.find(" - |"), std::string::npos);  // tr and lr have no positives
}

// The figures draw what the metrics say: every operating point of the PR curve, every calibration bin with samples.
TEST(PredictionReport, FigureCurvesAreTheMetricsPoints) {
  const StepMetrics m = cruise_heavy_metrics();
  const std::vector<ClassCurve> pr = pr_curves(m);
  ASSERT_EQ(pr.size(), action_count);
  for (std::size_t c = 0; c < action_count; ++c) {
    EXPECT_EQ(pr[c].action, data::all_actions[c]);
    const std::vector<PrCurvePoint>& points = m.classes[c].pr_curve;
    ASSERT_EQ(pr[c].x.size(), points.size());
    ASSERT_EQ(pr[c].y.size(), points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      EXPECT_EQ(pr[c].x[i], points[i].recall);
      EXPECT_EQ(pr[c].y[i], points[i].precision);
    }
  }
  EXPECT_EQ(pr[0].legend, fmt::format("c  AP {:.1f}", 100 * *m.classes[0].ap));
  EXPECT_EQ(pr[2].legend, "tr  AP -");  // no positives: no AP, no points
  EXPECT_TRUE(pr[2].x.empty());

  const std::vector<ClassCurve> reliability = reliability_curves(m);
  ASSERT_EQ(reliability.size(), action_count);
  for (std::size_t c = 0; c < action_count; ++c) {
    std::vector<double> x, y;
    for (const CalibrationBin& b : m.classes[c].calibration) {
      if (b.count == 0) continue;
      x.push_back(b.mean_predicted);
      y.push_back(b.observed_share);
    }
    EXPECT_EQ(reliability[c].x, x);
    EXPECT_EQ(reliability[c].y, y);
    EXPECT_EQ(reliability[c].legend,
              fmt::format("{}  ECE {:.3f}", data::to_code(data::all_actions[c]), m.classes[c].ece));
  }
  // tr is predicted 0 everywhere: one bin (the first) holds all its pairs.
  EXPECT_EQ(reliability[2].x, std::vector<double>{0.0});
  EXPECT_EQ(reliability[2].y, std::vector<double>{0.0});
}

// The heat map's cells: rare truths folded into "other", each row in shares of its truth samples (top-2 rows sum to 2).
TEST(PredictionReport, ShownSequenceConfusionFoldsRareTruthsIntoOther) {
  std::vector<ActionSequence> truth(12, ActionSequence{A::cruise});
  std::vector<std::vector<ActionSequence>> ranked(12, {{A::cruise}, {A::turn_left}});
  truth.push_back({A::change_left});  // 1 sample of ll and 2 of tr: both under "other"
  ranked.push_back({{A::change_left}, {A::cruise}});
  for (int i = 0; i < 2; ++i) {
    truth.push_back({A::turn_right});
    ranked.push_back({{A::cruise}, {A::turn_right}});
  }
  const SequenceMetrics s = score_sequences(truth, ranked);
  const ShownSequenceConfusion shown = shown_sequence_confusion(s.top2);
  EXPECT_EQ(shown.ranks, 2u);
  EXPECT_EQ(shown.min_truth_samples, kMinSequenceSamples);
  ASSERT_EQ(shown.labels, (std::vector<std::string>{"c", "other"}));
  ASSERT_EQ(shown.row_shares.size(), 2u);
  // c: 12 samples, each predicted c then tl (tl is a column of "other" now).
  EXPECT_EQ(shown.row_shares[0], (std::vector<double>{1.0, 1.0}));
  // other: 3 samples with 6 predictions: c three times (twice for tr, once for ll), ll once, tr twice.
  EXPECT_DOUBLE_EQ(shown.row_shares[1][0], 3.0 / 3);
  EXPECT_DOUBLE_EQ(shown.row_shares[1][1], 3.0 / 3);
  // Every label shown when the threshold is 0, no "other"; a label never the truth has an all-zero row.
  const ShownSequenceConfusion all = shown_sequence_confusion(s.top2, 0);
  EXPECT_EQ(all.labels, s.top2.labels);
  const auto tl = std::find(all.labels.begin(), all.labels.end(), "tl") - all.labels.begin();
  EXPECT_EQ(all.row_shares[static_cast<std::size_t>(tl)], std::vector<double>(all.labels.size(), 0.0));
}

}  // namespace
}  // namespace actseq::eval
