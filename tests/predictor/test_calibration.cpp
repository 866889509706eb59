// The calibration of a network's probabilities (temperature + class bias): the fit recovers a known distortion of
// synthetic logits and leaves calibrated ones alone, its probabilities move the way the labels say, and
// calibration.json reads back and refuses what it must.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/predictor/calibration.hpp"

namespace actseq::predictor {
namespace {

using data::Action;

// splitmix64 as a uniform in [0, 1): the same numbers on every platform (std:: distributions are not).
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : state_(seed) {}
  double operator()() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

struct Synthetic {
  std::vector<float> logits;
  std::vector<Action> labels;
};

// `pairs` rows of logits with a cruise-heavy prior, and labels drawn from softmax(z / T + b) of `truth`: a network
// whose logits are `truth`'s distortion of the real probabilities.
Synthetic draw(const Calibration& truth, std::size_t pairs, std::uint64_t seed) {
  Uniform uniform(seed);
  Synthetic s;
  const std::array<double, 5> prior = {2.0, 0.0, -0.5, -0.3, -0.1};
  for (std::size_t i = 0; i < pairs; ++i) {
    std::array<float, 5> z{};
    for (std::size_t k = 0; k < 5; ++k) z[k] = static_cast<float>(prior[k] + 3.0 * (uniform() - 0.5));
    std::array<float, 5> p{};
    calibrated_probabilities(truth, z, p);
    double u = uniform();
    std::size_t label = 4;
    for (std::size_t k = 0; k < 5; ++k) {
      if (u < p[k]) {
        label = k;
        break;
      }
      u -= p[k];
    }
    s.logits.insert(s.logits.end(), z.begin(), z.end());
    s.labels.push_back(static_cast<Action>(label));
  }
  return s;
}

TEST(Calibration, TheFitRecoversAKnownTemperatureAndClassShift) {
  // An over-confident network that over-predicts lane changes (as results/models/cpu does): the fit must find the
  // inverse distortion, each class's shift on its own.
  Calibration truth;
  truth.temperature = 1.6;
  truth.bias = {0.7, 0.2, -0.1, -0.5, -0.3};  // sums to 0: the fit's centring
  const Synthetic s = draw(truth, 200000, 7);
  const CalibrationFit fit = fit_calibration(s.logits, s.labels);
  EXPECT_NEAR(fit.calibration.temperature, 1.6, 0.04);
  for (std::size_t k = 0; k < 5; ++k) EXPECT_NEAR(fit.calibration.bias[k], truth.bias[k], 0.04) << k;
  EXPECT_LT(fit.nll_after, fit.nll_before - 0.01);
  EXPECT_EQ(fit.pairs, 200000U);
  EXPECT_LT(fit.iterations, 30U);
  EXPECT_NEAR(calibrated_nll(fit.calibration, s.logits, s.labels), fit.nll_after, 1e-12);

  // The same inputs give the same bits (no random state, a fixed summation order).
  const CalibrationFit again = fit_calibration(s.logits, s.labels);
  EXPECT_EQ(again.calibration, fit.calibration);
}

TEST(Calibration, LogitsThatAreAlreadyCalibratedStayAsTheyAre) {
  const Synthetic s = draw(Calibration{}, 100000, 3);
  const CalibrationFit fit = fit_calibration(s.logits, s.labels);
  EXPECT_NEAR(fit.calibration.temperature, 1.0, 0.03);
  for (const double b : fit.calibration.bias) EXPECT_NEAR(b, 0.0, 0.04);
  EXPECT_NEAR(fit.nll_after, fit.nll_before, 1e-3);
}

TEST(Calibration, AClassThatNeverOccursGetsAFiniteNegativeBias) {
  Synthetic s = draw(Calibration{}, 20000, 5);
  for (Action& a : s.labels)
    if (a == Action::change_right) a = Action::cruise;
  const CalibrationFit fit = fit_calibration(s.logits, s.labels);
  EXPECT_TRUE(std::isfinite(fit.calibration.bias[4]));
  EXPECT_LT(fit.calibration.bias[4], -5.0);
  EXPECT_GT(fit.calibration.bias[0], fit.calibration.bias[1]);
  validate_calibration(fit.calibration, "fit");  // within the file's ranges
}

TEST(Calibration, ProbabilitiesMoveTheWayTheBiasSays) {
  const std::vector<float> logits = {2.0F,  0.5F, -1.0F, 1.0F, 0.0F,  // three rows of five
                                     -3.0F, 0.0F, 0.0F,  0.0F, 0.0F,  //
                                     0.0F,  0.0F, 0.0F,  0.0F, 0.0F};
  std::vector<float> plain(logits.size());
  calibrated_probabilities(Calibration{}, logits, plain);
  // T = 1, b = 0 is the softmax.
  double sum = 0;
  for (std::size_t k = 0; k < 5; ++k) sum += std::exp(logits[k]);
  EXPECT_NEAR(plain[0], std::exp(2.0) / sum, 1e-7);

  Calibration less_ll;
  less_ll.bias = {0.2, 0.0, 0.0, -1.0, 0.0};
  std::vector<float> calibrated(logits.size());
  calibrated_probabilities(less_ll, logits, calibrated);
  for (std::size_t row = 0; row < 2; ++row) {
    EXPECT_LT(calibrated[row * 5 + 3], plain[row * 5 + 3]) << row;  // ll down
    EXPECT_GT(calibrated[row * 5 + 0], plain[row * 5 + 0]) << row;  // c up
    double total = 0;
    for (std::size_t k = 0; k < 5; ++k) total += calibrated[row * 5 + k];
    EXPECT_NEAR(total, 1.0, 1e-6);
  }
  Calibration soft;
  soft.temperature = 2.0;
  calibrated_probabilities(soft, logits, calibrated);
  EXPECT_LT(calibrated[0], plain[0]);     // the top class loses its share
  EXPECT_GT(calibrated[2], plain[2]);     // the bottom one gains
  EXPECT_FLOAT_EQ(calibrated[10], 0.2F);  // equal logits stay uniform
}

TEST(Calibration, NoPairsMismatchedSizesAndNonFiniteLogitsAreRefused) {
  EXPECT_THROW(fit_calibration({}, {}), ConfigError);
  const std::vector<float> logits(10, 0.0F);
  const std::vector<Action> one = {Action::cruise};
  EXPECT_THROW(fit_calibration(logits, one), ConfigError);
  std::vector<float> bad(5, 0.0F);
  bad[2] = NAN;
  EXPECT_THROW(fit_calibration(bad, one), ConfigError);
}

CalibrationRecord a_record() {
  CalibrationRecord r;
  r.calibration.temperature = 0.8874495829806112;
  r.calibration.bias = {0.75, 0.43, 0.38, -0.82, -0.73};
  r.dataset = "/data/ds";
  r.dataset_content_hash = "56ecf0768487aabb";
  r.split = "val";
  r.labels = "automatic";
  r.samples = 3;
  r.pairs = 90;
  r.nll_before = 0.57;
  r.nll_after = 0.43;
  r.iterations = 5;
  return r;
}

void expect_error(const std::function<void()>& call, const std::string& expected) {
  try {
    call();
    FAIL() << "accepted; expected " << expected;
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), expected);
  }
}

TEST(CalibrationFile, RoundTripsAndRefusesWhatWouldChangePredictionsSilently) {
  const std::string text = format_calibration(a_record());
  const CalibrationRecord back = parse_calibration(text, "m/calibration.json");
  EXPECT_EQ(back.calibration, a_record().calibration);  // bit for bit
  EXPECT_EQ(back.dataset_content_hash, "56ecf0768487aabb");
  EXPECT_EQ(back.pairs, 90U);

  const auto with = [&](const std::string& from, const std::string& to) {
    std::string changed = text;
    const auto at = changed.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return changed.replace(at, from.size(), to);
  };
  const std::string file = "m/calibration.json";
  expect_error([&] { parse_calibration(with("\"ll\"", "\"l1\""), file); },
               "m/calibration.json: calibration.bias: unknown key \"l1\"");
  expect_error([&] { parse_calibration(with("\"temperature\"", "\"temperatur\""), file); },
               "m/calibration.json: calibration: unknown key \"temperatur\"");
  expect_error([&] { parse_calibration(with("0.8874495829806112", "0"), file); },
               "m/calibration.json: temperature 0 is outside [0.01, 100]");
  expect_error([&] { parse_calibration(with("-0.82", "\"-0.82\""), file); },
               "m/calibration.json: calibration.bias.ll: expected a number");
  expect_error([&] { parse_calibration(with("-0.82", "-80"), file); },
               "m/calibration.json: bias of ll is -80, outside [-50, 50]");
  EXPECT_THROW(parse_calibration("[1, 2]", file), InputError);
  EXPECT_THROW(parse_calibration(text.substr(0, text.size() / 2), file), InputError);
}

}  // namespace
}  // namespace actseq::predictor
