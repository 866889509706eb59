#include "actseq/predictor/calibration.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/strict_json.hpp"

namespace actseq::predictor {

namespace {

using nlohmann::json;
constexpr std::size_t kClasses = data::action_count;
constexpr int kParameters = 1 + static_cast<int>(kClasses);  // 1 / T, then the five biases
using Vector = Eigen::Matrix<double, kParameters, 1>;
using Matrix = Eigen::Matrix<double, kParameters, kParameters>;

// Per pair, on b and on 1 / T - 1: keeps the fit finite where the labels alone would push it to infinity (a class
// that never occurs, a split the network ranks perfectly) without moving a real fit measurably.
constexpr double kRidge = 1e-6;
constexpr double kMinInverseTemperature = 0.01;  // T <= 100
constexpr double kMaxInverseTemperature = 100;   // T >= 0.01
constexpr std::size_t kMaxIterations = 100;
constexpr double kStopDecrement = 1e-14;  // half the squared Newton decrement: the objective's expected gain

Calibration from_parameters(const Vector& theta) {
  Calibration c;
  c.temperature = 1.0 / theta[0];
  for (std::size_t k = 0; k < kClasses; ++k) c.bias[k] = theta[static_cast<int>(k) + 1];
  return c;
}

void check_sizes(std::span<const float> logits, std::span<const data::Action> labels) {
  if (labels.empty()) throw ConfigError("calibration: no (sample, step) pairs to fit on");
  if (logits.size() != labels.size() * kClasses)
    throw ConfigError(
        fmt::format("calibration: {} logits for {} pairs of {} classes", logits.size(), labels.size(), kClasses));
  for (const float z : logits)
    if (!std::isfinite(z)) throw ConfigError("calibration: the network gave a non-finite logit");
  for (const data::Action y : labels)
    if (static_cast<std::size_t>(y) >= kClasses) throw ConfigError("calibration: a label outside the five classes");
}

// Softmax of u into p; returns log-sum-exp(u).
double softmax_row(const std::array<double, kClasses>& u, std::array<double, kClasses>& p) {
  const double top = *std::max_element(u.begin(), u.end());
  double sum = 0;
  for (std::size_t k = 0; k < kClasses; ++k) {
    p[k] = std::exp(u[k] - top);
    sum += p[k];
  }
  for (double& value : p) value /= sum;
  return top + std::log(sum);
}

double penalty(const Vector& theta) {
  return 0.5 * kRidge * ((theta[0] - 1.0) * (theta[0] - 1.0) + theta.tail<kParameters - 1>().squaredNorm());
}

// The mean NLL at theta, plus the ridge; with `gradient` and `hessian`, their values too.
double objective(const Vector& theta, std::span<const float> logits, std::span<const data::Action> labels,
                 Vector* gradient = nullptr, Matrix* hessian = nullptr) {
  double total = 0;
  Vector g = Vector::Zero();
  Matrix h = Matrix::Zero();
  std::array<double, kClasses> z{};
  std::array<double, kClasses> u{};
  std::array<double, kClasses> p{};
  for (std::size_t i = 0; i < labels.size(); ++i) {
    for (std::size_t k = 0; k < kClasses; ++k) {
      z[k] = logits[i * kClasses + k];
      u[k] = theta[0] * z[k] + theta[static_cast<int>(k) + 1];
    }
    const auto y = static_cast<std::size_t>(labels[i]);
    total += softmax_row(u, p) - u[y];
    if (gradient == nullptr) continue;
    double mean_z = 0;
    for (std::size_t k = 0; k < kClasses; ++k) mean_z += p[k] * z[k];
    g[0] += mean_z - z[y];
    for (std::size_t k = 0; k < kClasses; ++k) {
      const int bk = static_cast<int>(k) + 1;
      g[bk] += p[k] - (k == y ? 1.0 : 0.0);
      h(0, 0) += p[k] * (z[k] - mean_z) * (z[k] - mean_z);
      h(0, bk) += p[k] * (z[k] - mean_z);
      for (std::size_t j = 0; j < kClasses; ++j) {
        h(bk, static_cast<int>(j) + 1) += (k == j ? p[k] : 0.0) - p[k] * p[j];
      }
    }
  }
  const auto n = static_cast<double>(labels.size());
  const double value = total / n + penalty(theta);
  if (gradient != nullptr) {
    for (int k = 1; k < kParameters; ++k) h(k, 0) = h(0, k);
    Vector from_ridge = theta;
    from_ridge[0] -= 1.0;
    *gradient = g / n + kRidge * from_ridge;
    *hessian = h / n;
    hessian->diagonal().array() += kRidge;
  }
  return value;
}

const std::array<std::string, kClasses>& class_codes() {
  static const std::array<std::string, kClasses> codes = [] {
    std::array<std::string, kClasses> out;
    for (std::size_t k = 0; k < kClasses; ++k) out[k] = std::string(data::to_code(data::all_actions[k]));
    return out;
  }();
  return codes;
}

// A JSON object's keys, each read at most once; refuse_unknown after the known ones.
void refuse_unknown(const json& object, const std::set<std::string>& known, const std::string& where) {
  for (const auto& item : object.items())
    if (known.count(item.key()) == 0) throw InputError(fmt::format("{}: unknown key \"{}\"", where, item.key()));
}

const json& member(const json& object, const std::string& key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) throw InputError(fmt::format("{}: missing \"{}\"", where, key));
  return *it;
}

double number(const json& value, const std::string& where) {
  if (!value.is_number()) throw InputError(fmt::format("{}: expected a number", where));
  return value.get<double>();
}

std::uint64_t count(const json& value, const std::string& where) {
  if (!value.is_number_unsigned()) throw InputError(fmt::format("{}: expected a non-negative integer", where));
  return value.get<std::uint64_t>();
}

std::string text(const json& value, const std::string& where) {
  if (!value.is_string()) throw InputError(fmt::format("{}: expected a string", where));
  return value.get<std::string>();
}

}  // namespace

CalibrationFit fit_calibration(std::span<const float> logits, std::span<const data::Action> labels) {
  check_sizes(logits, labels);
  Vector theta = Vector::Zero();
  theta[0] = 1.0;  // T = 1, b = 0: the network as it is
  CalibrationFit fit;
  fit.pairs = labels.size();
  fit.nll_before = calibrated_nll(Calibration{}, logits, labels);
  Vector gradient;
  Matrix hessian;
  double value = objective(theta, logits, labels, &gradient, &hessian);
  for (; fit.iterations < kMaxIterations; ++fit.iterations) {
    const Vector step = -hessian.ldlt().solve(gradient);
    const double slope = gradient.dot(step);  // < 0 for a positive definite Hessian
    if (!(slope < 0) || -0.5 * slope < kStopDecrement) break;
    // Backtracking (Armijo), staying at T in [0.01, 100]: the objective is convex, so this ends at its minimum.
    double t = 1.0;
    Vector next = theta + step;
    double next_value = 0;
    int halvings = 0;
    for (; halvings < 60; ++halvings, t *= 0.5) {
      next = theta + t * step;
      if (next[0] < kMinInverseTemperature || next[0] > kMaxInverseTemperature) continue;
      next_value = objective(next, logits, labels);
      if (next_value <= value + 1e-4 * t * slope) break;
    }
    if (halvings == 60) break;  // no decrease left at double precision
    theta = next;
    value = objective(theta, logits, labels, &gradient, &hessian);
  }
  // Centre the biases: the softmax ignores a common shift, and the ridge has made it nearly 0 already.
  const double mean_bias = theta.tail<kParameters - 1>().mean();
  theta.tail<kParameters - 1>().array() -= mean_bias;
  fit.calibration = from_parameters(theta);
  fit.nll_after = calibrated_nll(fit.calibration, logits, labels);
  return fit;
}

double calibrated_nll(const Calibration& calibration, std::span<const float> logits,
                      std::span<const data::Action> labels) {
  check_sizes(logits, labels);
  Vector theta;
  theta[0] = 1.0 / calibration.temperature;
  for (std::size_t k = 0; k < kClasses; ++k) theta[static_cast<int>(k) + 1] = calibration.bias[k];
  return objective(theta, logits, labels) - penalty(theta);
}

void calibrated_probabilities(const Calibration& calibration, std::span<const float> logits,
                              std::span<float> probabilities) {
  if (logits.size() != probabilities.size() || logits.size() % kClasses != 0)
    throw InternalError(
        fmt::format("calibration: {} logits into {} probabilities", logits.size(), probabilities.size()));
  const double inverse_temperature = 1.0 / calibration.temperature;
  std::array<double, kClasses> u{};
  std::array<double, kClasses> p{};
  for (std::size_t i = 0; i < logits.size(); i += kClasses) {
    for (std::size_t k = 0; k < kClasses; ++k) u[k] = inverse_temperature * logits[i + k] + calibration.bias[k];
    softmax_row(u, p);
    for (std::size_t k = 0; k < kClasses; ++k) probabilities[i + k] = static_cast<float>(p[k]);
  }
}

void validate_calibration(const Calibration& calibration, const std::string& source) {
  const double t = calibration.temperature;
  if (!std::isfinite(t) || t < 0.01 || t > 100)
    throw ConfigError(fmt::format("{}: temperature {} is outside [0.01, 100]", source, t));
  for (std::size_t k = 0; k < kClasses; ++k) {
    const double b = calibration.bias[k];
    if (!std::isfinite(b) || std::abs(b) > 50)
      throw ConfigError(fmt::format("{}: bias of {} is {}, outside [-50, 50]", source, class_codes()[k], b));
  }
}

CalibrationRecord parse_calibration(std::string_view json_text, const std::string& source) {
  json root;
  try {
    root = parse_json_strict(json_text, source);
  } catch (const json::parse_error& e) {
    throw InputError(source, std::nullopt, fmt::format("not valid JSON: {}", e.what()));
  }
  CalibrationRecord record;
  try {
    if (!root.is_object()) throw InputError("calibration: expected an object");
    refuse_unknown(root, {"method", "temperature", "bias", "fitted_on", "nll_before", "nll_after", "iterations"},
                   "calibration");
    if (text(member(root, "method", "calibration"), "calibration.method") != "temperature + class bias")
      throw InputError("calibration.method: expected \"temperature + class bias\"");
    record.calibration.temperature = number(member(root, "temperature", "calibration"), "calibration.temperature");
    const json& bias = member(root, "bias", "calibration");
    if (!bias.is_object()) throw InputError("calibration.bias: expected an object of the five classes");
    refuse_unknown(bias, {class_codes().begin(), class_codes().end()}, "calibration.bias");
    for (std::size_t k = 0; k < kClasses; ++k) {
      const std::string where = "calibration.bias." + class_codes()[k];
      record.calibration.bias[k] = number(member(bias, class_codes()[k], "calibration.bias"), where);
    }
    const json& fitted = member(root, "fitted_on", "calibration");
    if (!fitted.is_object()) throw InputError("calibration.fitted_on: expected an object");
    refuse_unknown(fitted, {"dataset", "dataset_content_hash", "split", "labels", "samples", "pairs"},
                   "calibration.fitted_on");
    record.dataset = text(member(fitted, "dataset", "fitted_on"), "fitted_on.dataset");
    record.dataset_content_hash =
        text(member(fitted, "dataset_content_hash", "fitted_on"), "fitted_on.dataset_content_hash");
    record.split = text(member(fitted, "split", "fitted_on"), "fitted_on.split");
    record.labels = text(member(fitted, "labels", "fitted_on"), "fitted_on.labels");
    record.samples = count(member(fitted, "samples", "fitted_on"), "fitted_on.samples");
    record.pairs = count(member(fitted, "pairs", "fitted_on"), "fitted_on.pairs");
    record.nll_before = number(member(root, "nll_before", "calibration"), "calibration.nll_before");
    record.nll_after = number(member(root, "nll_after", "calibration"), "calibration.nll_after");
    record.iterations = count(member(root, "iterations", "calibration"), "calibration.iterations");
  } catch (const InputError& e) {
    throw InputError(source, std::nullopt, e.what());
  }
  validate_calibration(record.calibration, source);
  return record;
}

CalibrationRecord read_calibration(const std::filesystem::path& path) {
  return parse_calibration(read_file(path), path.string());
}

std::string format_calibration(const CalibrationRecord& record) {
  json bias = json::object();
  for (std::size_t k = 0; k < kClasses; ++k) bias[class_codes()[k]] = record.calibration.bias[k];
  const json root = {
      {"method", "temperature + class bias"},
      {"temperature", record.calibration.temperature},
      {"bias", bias},
      {"fitted_on",
       {{"dataset", record.dataset},
        {"dataset_content_hash", record.dataset_content_hash},
        {"split", record.split},
        {"labels", record.labels},
        {"samples", record.samples},
        {"pairs", record.pairs}}},
      {"nll_before", record.nll_before},
      {"nll_after", record.nll_after},
      {"iterations", record.iterations},
  };
  return root.dump(2) + "\n";
}

}  // namespace actseq::predictor
