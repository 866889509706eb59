#include "actseq/labeler/lateral_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace actseq::labeler {

namespace {

// Sums of the basis a = 1 - g, b = g over the samples, for one (start, end).
struct BasisSums {
  double aa = 0, ab = 0, bb = 0, ad = 0, bd = 0;
};

// The 2x2 regularised least squares in (from, to) and its cost, in nats.
LateralFit solve(const BasisSums& s, double dd, double from_level, double to_level, double inv_r, double inv_prior) {
  const double m00 = s.aa * inv_r + inv_prior, m01 = s.ab * inv_r, m11 = s.bb * inv_r + inv_prior;
  const double r0 = s.ad * inv_r + inv_prior * from_level, r1 = s.bd * inv_r + inv_prior * to_level;
  const double det = m00 * m11 - m01 * m01;
  LateralFit fit;
  fit.from_m = (r0 * m11 - r1 * m01) / det;
  fit.to_m = (m00 * r1 - m01 * r0) / det;
  const double d0 = fit.from_m, d1 = fit.to_m;
  const double residual = dd - 2 * d0 * s.ad - 2 * d1 * s.bd + d0 * d0 * s.aa + 2 * d0 * d1 * s.ab + d1 * d1 * s.bb;
  fit.cost_nats = 0.5 * (std::max(residual, 0.0) * inv_r + inv_prior * ((d0 - from_level) * (d0 - from_level) +
                                                                         (d1 - to_level) * (d1 - to_level)));
  return fit;
}

// Basis sums for any profile, summing over the samples (O(n)).
class DirectSums {
 public:
  DirectSums(std::span<const double> t, std::span<const double> d, LateralProfile profile)
      : t_(t), d_(d), profile_(profile) {}
  BasisSums operator()(double start, double end) const {
    BasisSums s;
    const double length = end - start;
    for (std::size_t i = 0; i < t_.size(); ++i) {
      const double tau = std::clamp((t_[i] - start) / length, 0.0, 1.0);
      const double g = profile_ == LateralProfile::cosine ? 0.5 * (1 - std::cos(std::numbers::pi * tau)) : tau;
      const double a = 1 - g;
      s.aa += a * a;
      s.ab += a * g;
      s.bb += g * g;
      s.ad += a * d_[i];
      s.bd += g * d_[i];
    }
    return s;
  }

 private:
  std::span<const double> t_, d_;
  LateralProfile profile_;
};

// Basis sums of the constant-rate ramp in O(log n) from prefix sums of 1, t, t^2, d, t d (t shifted to t_ref
// against cancellation: Argoverse timestamps are ~1e9 s).
class RampSums {
 public:
  RampSums(std::span<const double> t, std::span<const double> d) : t_(t) {
    const std::size_t n = t.size();
    ref_ = n ? t[0] : 0.0;
    s1_.assign(n + 1, 0);
    s2_.assign(n + 1, 0);
    sd_.assign(n + 1, 0);
    s_td_.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const double u = t[i] - ref_;
      s1_[i + 1] = s1_[i] + u;
      s2_[i + 1] = s2_[i] + u * u;
      sd_[i + 1] = sd_[i] + d[i];
      s_td_[i + 1] = s_td_[i] + u * d[i];
    }
  }
  BasisSums operator()(double start, double end) const {
    // Samples with t <= start have g = 0, t >= end have g = 1, the ones between g = (t - start) / length.
    const auto n = t_.size();
    const std::size_t lo = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), start) - t_.begin());
    const std::size_t hi = static_cast<std::size_t>(std::lower_bound(t_.begin(), t_.end(), end) - t_.begin());
    const double length = end - start, u0 = start - ref_;
    const double count = static_cast<double>(hi - lo);
    const double sum_t = s1_[hi] - s1_[lo], sum_tt = s2_[hi] - s2_[lo];
    const double sum_d = sd_[hi] - sd_[lo], sum_td = s_td_[hi] - s_td_[lo];
    const double g = (sum_t - count * u0) / length;
    const double gg = (sum_tt - 2 * u0 * sum_t + count * u0 * u0) / (length * length);
    const double gd = (sum_td - u0 * sum_d) / length;
    BasisSums s;
    const double after = static_cast<double>(n - hi);
    const double d_after = sd_[n] - sd_[hi];
    s.aa = static_cast<double>(lo) + count - 2 * g + gg;
    s.ab = g - gg;
    s.bb = after + gg;
    s.bd = d_after + gd;
    s.ad = sd_[n] - s.bd;
    return s;
  }

 private:
  std::span<const double> t_;
  double ref_ = 0;
  std::vector<double> s1_, s2_, sd_, s_td_;
};

template <typename Sums>
std::optional<LateralFit> grid_search(const LateralFitProblem& p, const ActionParams& params, double noise_sigma_m,
                                      const Sums& sums) {
  double dd = 0;
  for (double d : p.offset_m) dd += d * d;
  const double inv_r = 1.0 / (noise_sigma_m * noise_sigma_m);
  const double inv_prior = 1.0 / (params.lane_level_sigma_m * params.lane_level_sigma_m);
  const double min_len = params.lane_change_min_duration_s, max_len = params.lane_change_max_duration_s;
  std::optional<LateralFit> best;
  const auto evaluate = [&](double start, double end) {
    const double length = end - start;
    if (!(length >= min_len - 1e-9 && length <= max_len + 1e-9)) return;
    LateralFit fit = solve(sums(start, end), dd, p.from_level_m, p.to_level_m, inv_r, inv_prior);
    if (!best || fit.cost_nats < best->cost_nats) {
      fit.start_s = start;
      fit.end_s = end;
      best = fit;
    }
  };
  const auto scan = [&](double start_lo, double start_hi, double end_lo, double end_hi, double step) {
    const auto steps = [&](double lo, double hi) { return static_cast<int>(std::floor((hi - lo) / step + 1e-9)); };
    const int start_steps = steps(start_lo, start_hi), end_steps = steps(end_lo, end_hi);
    for (int i = 0; i <= start_steps; ++i) {
      const double start = start_lo + i * step;
      // Only ends within the duration limits of this start.
      const int j0 = std::max(0, static_cast<int>(std::ceil((start + min_len - end_lo) / step - 1e-9)));
      const int j1 = std::min(end_steps, static_cast<int>(std::floor((start + max_len - end_lo) / step + 1e-9)));
      for (int j = j0; j <= j1; ++j) evaluate(start, end_lo + j * step);
    }
  };
  if (p.t_s.empty() || p.start_max_s < p.start_min_s || p.end_max_s < p.end_min_s) return std::nullopt;
  scan(p.start_min_s, p.start_max_s, p.end_min_s, p.end_max_s, params.fit_coarse_step_s);
  if (!best) return std::nullopt;
  const double c = params.fit_coarse_step_s;
  const LateralFit coarse = *best;
  scan(std::max(p.start_min_s, coarse.start_s - c), std::min(p.start_max_s, coarse.start_s + c),
       std::max(p.end_min_s, coarse.end_s - c), std::min(p.end_max_s, coarse.end_s + c), params.fit_fine_step_s);
  return best;
}

}  // namespace

std::optional<LateralFit> fit_lateral_move(const LateralFitProblem& problem, const ActionParams& params,
                                           double noise_sigma_m) {
  if (params.lane_change_profile == LateralProfile::constant_rate)
    return grid_search(problem, params, noise_sigma_m, RampSums(problem.t_s, problem.offset_m));
  return grid_search(problem, params, noise_sigma_m,
                     DirectSums(problem.t_s, problem.offset_m, params.lane_change_profile));
}

double keep_lane_cost(std::span<const double> offset_m, double level_m, const ActionParams& params,
                      double noise_sigma_m) {
  const double inv_r = 1.0 / (noise_sigma_m * noise_sigma_m);
  const double inv_prior = 1.0 / (params.lane_level_sigma_m * params.lane_level_sigma_m);
  double sum = 0, sum_sq = 0;
  for (double d : offset_m) {
    sum += d;
    sum_sq += d * d;
  }
  const double n = static_cast<double>(offset_m.size());
  const double level = (sum * inv_r + inv_prior * level_m) / (n * inv_r + inv_prior);
  const double residual = sum_sq - 2 * level * sum + n * level * level;
  return 0.5 * (std::max(residual, 0.0) * inv_r + inv_prior * (level - level_m) * (level - level_m));
}

}  // namespace actseq::labeler
