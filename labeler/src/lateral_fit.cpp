#include "actseq/labeler/lateral_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace actseq::labeler {

namespace {

// Sums of the basis a = 1 - g, b = g over the samples, for one (start, end), with y = the offsets moved to the
// front (y = d + yaw term): a.a, a.b, b.b, a.y, b.y, y.y.
struct BasisSums {
  double aa = 0, ab = 0, bb = 0, ad = 0, bd = 0, dd = 0;
};

// The 2x2 regularised least squares in (from, to) and its cost, in nats.
LateralFit solve(const BasisSums& s, double from_level, double to_level, double inv_r, double inv_prior) {
  const double m00 = s.aa * inv_r + inv_prior, m01 = s.ab * inv_r, m11 = s.bb * inv_r + inv_prior;
  const double r0 = s.ad * inv_r + inv_prior * from_level, r1 = s.bd * inv_r + inv_prior * to_level;
  const double det = m00 * m11 - m01 * m01;
  LateralFit fit;
  fit.from_m = (r0 * m11 - r1 * m01) / det;
  fit.to_m = (m00 * r1 - m01 * r0) / det;
  const double d0 = fit.from_m, d1 = fit.to_m;
  const double residual = s.dd - 2 * d0 * s.ad - 2 * d1 * s.bd + d0 * d0 * s.aa + 2 * d0 * d1 * s.ab + d1 * d1 * s.bb;
  fit.cost_nats = 0.5 * (std::max(residual, 0.0) * inv_r +
                         inv_prior * ((d0 - from_level) * (d0 - from_level) + (d1 - to_level) * (d1 - to_level)));
  return fit;
}

// Yaw shape over the move, mean 1 (the yaw term is lever * mean lateral speed * shape): a car cannot yaw at once,
// so for the straight ramp the yaw builds up linearly to twice its mean at mid-move and unwinds (SUMO does exactly
// this, to 10 degrees); for the S-curve it follows the lateral speed.
double yaw_shape(LateralProfile profile, double tau) {
  if (profile == LateralProfile::cosine) return 0.5 * std::numbers::pi * std::sin(std::numbers::pi * tau);
  return 2.0 * (1.0 - std::abs(2.0 * tau - 1.0));
}

// Basis sums for any profile, summing over the samples (O(n)).
class DirectSums {
 public:
  DirectSums(const LateralFitProblem& p, LateralProfile profile)
      : t_(p.t_s), d_(p.offset_m), lever_(p.yaw_lever_s), move_(p.to_level_m - p.from_level_m), profile_(profile) {}
  BasisSums operator()(double start, double end) const {
    BasisSums s;
    const double length = end - start;
    for (std::size_t i = 0; i < t_.size(); ++i) {
      const double tau = std::clamp((t_[i] - start) / length, 0.0, 1.0);
      const double g = profile_ == LateralProfile::cosine ? 0.5 * (1 - std::cos(std::numbers::pi * tau)) : tau;
      double y = d_[i];
      if (tau > 0 && tau < 1) y += lever_ * move_ / length * yaw_shape(profile_, tau);
      const double a = 1 - g;
      s.aa += a * a;
      s.ab += a * g;
      s.bb += g * g;
      s.ad += a * y;
      s.bd += g * y;
      s.dd += y * y;
    }
    return s;
  }

 private:
  std::span<const double> t_, d_;
  double lever_, move_;
  LateralProfile profile_;
};

// Basis sums of the constant-rate ramp in O(log n) from prefix sums of t, t^2, d, t d, d^2 (t shifted to t_ref
// against cancellation: Argoverse timestamps are ~1e9 s). Inside the move g = tau and y = d + e with the yaw term
// e = k * 4 tau on the first half and k * 4 (1 - tau) on the second (k = lever * lateral speed), so every sum is
// a polynomial in tau over a range of samples.
class RampSums {
 public:
  explicit RampSums(const LateralFitProblem& p)
      : t_(p.t_s), lever_(p.yaw_lever_s), move_(p.to_level_m - p.from_level_m) {
    const std::size_t n = t_.size();
    ref_ = n ? t_[0] : 0.0;
    for (auto* v : {&s1_, &s2_, &sd_, &s_td_, &sdd_}) v->assign(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const double t = t_[i] - ref_, d = p.offset_m[i];
      s1_[i + 1] = s1_[i] + t;
      s2_[i + 1] = s2_[i] + t * t;
      sd_[i + 1] = sd_[i] + d;
      s_td_[i + 1] = s_td_[i] + t * d;
      sdd_[i + 1] = sdd_[i] + d * d;
    }
  }
  BasisSums operator()(double start, double end) const {
    // Samples with t <= start have g = 0, t >= end have g = 1, the ones between g = tau = (t - start) / length.
    const std::size_t n = t_.size();
    const std::size_t lo = index_after(start), hi = index_at_or_after(end);
    const double length = end - start, u0 = start - ref_;
    const Range inside = range(lo, hi, u0, length);
    BasisSums s;
    s.aa = static_cast<double>(lo) + inside.n - 2 * inside.tau + inside.tau2;
    s.ab = inside.tau - inside.tau2;
    s.bb = static_cast<double>(n - hi) + inside.tau2;
    double y = inside.d, gy = inside.tau_d, yy = sdd_[n];
    if (lever_ != 0) {
      const double k = lever_ * move_ / length;
      const std::size_t half = std::clamp(index_at_or_after(0.5 * (start + end)), lo, hi);
      const Range rise = range(lo, half, u0, length), fall = range(half, hi, u0, length);
      const double e = 4 * k * (rise.tau + fall.n - fall.tau);
      const double tau_e = 4 * k * (rise.tau2 + fall.tau - fall.tau2);
      const double e_d = 4 * k * (rise.tau_d + fall.d - fall.tau_d);
      const double e_e = 16 * k * k * (rise.tau2 + fall.n - 2 * fall.tau + fall.tau2);
      y += e;
      gy += tau_e;
      yy += 2 * e_d + e_e;
    }
    const double y_after = sd_[n] - sd_[hi];
    s.bd = y_after + gy;
    s.ad = (sd_[lo] + y + y_after) - s.bd;
    s.dd = yy;
    return s;
  }

 private:
  // Over samples [lo, hi): count, sums of tau, tau^2, d, tau d.
  struct Range {
    double n = 0, tau = 0, tau2 = 0, d = 0, tau_d = 0;
  };
  Range range(std::size_t lo, std::size_t hi, double u0, double length) const {
    const auto sum = [&](const std::vector<double>& v) { return v[hi] - v[lo]; };
    Range r;
    r.n = static_cast<double>(hi - lo);
    const double t1 = sum(s1_), t2 = sum(s2_);
    r.d = sum(sd_);
    r.tau = (t1 - r.n * u0) / length;
    r.tau2 = (t2 - 2 * u0 * t1 + r.n * u0 * u0) / (length * length);
    r.tau_d = (sum(s_td_) - u0 * r.d) / length;
    return r;
  }
  std::size_t index_after(double t) const {
    return static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin());
  }
  std::size_t index_at_or_after(double t) const {
    return static_cast<std::size_t>(std::lower_bound(t_.begin(), t_.end(), t) - t_.begin());
  }

  std::span<const double> t_;
  double lever_, move_;
  double ref_ = 0;
  std::vector<double> s1_, s2_, sd_, s_td_, sdd_;
};

template <typename Sums>
std::optional<LateralFit> grid_search(const LateralFitProblem& p, const ActionParams& params, double noise_sigma_m,
                                      const Sums& sums) {
  const double inv_r = 1.0 / (noise_sigma_m * noise_sigma_m);
  const double inv_prior = 1.0 / (params.lane_level_sigma_m * params.lane_level_sigma_m);
  const double min_len = params.lane_change_min_duration_s, max_len = params.lane_change_max_duration_s;
  std::optional<LateralFit> best;
  const auto evaluate = [&](double start, double end) {
    const double length = end - start;
    if (!(length >= min_len - 1e-9 && length <= max_len + 1e-9)) return;
    LateralFit fit = solve(sums(start, end), p.from_level_m, p.to_level_m, inv_r, inv_prior);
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
  // Refine around the best pair, the step shrinking by up to 5x a round, down to the fine step.
  for (double step = params.fit_coarse_step_s; step > params.fit_fine_step_s * (1 + 1e-9);) {
    const double finer = std::max(params.fit_fine_step_s, step / 5);
    const LateralFit around = *best;
    scan(std::max(p.start_min_s, around.start_s - step), std::min(p.start_max_s, around.start_s + step),
         std::max(p.end_min_s, around.end_s - step), std::min(p.end_max_s, around.end_s + step), finer);
    step = finer;
  }
  return best;
}

}  // namespace

std::optional<LateralFit> fit_lateral_move(const LateralFitProblem& problem, const ActionParams& params,
                                           double noise_sigma_m) {
  if (params.lane_change_profile == LateralProfile::constant_rate)
    return grid_search(problem, params, noise_sigma_m, RampSums(problem));
  return grid_search(problem, params, noise_sigma_m, DirectSums(problem, params.lane_change_profile));
}

double fitted_offset(const LateralFit& fit, LateralProfile profile, double t_s) {
  const double tau = std::clamp((t_s - fit.start_s) / (fit.end_s - fit.start_s), 0.0, 1.0);
  const double g = profile == LateralProfile::cosine ? 0.5 * (1 - std::cos(std::numbers::pi * tau)) : tau;
  return fit.from_m + (fit.to_m - fit.from_m) * g;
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
