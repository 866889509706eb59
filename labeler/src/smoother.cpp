#include "actseq/labeler/smoother.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "actseq/core/error.hpp"

namespace actseq::labeler {

Eigen::Matrix3d ConstantAccelerationModel::transition(double dt) const {
  Eigen::Matrix3d f;
  f << 1, dt, 0.5 * dt * dt, 0, 1, dt, 0, 0, 1;
  return f;
}

Eigen::Matrix3d ConstantAccelerationModel::process_noise(double dt) const {
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt, dt5 = dt4 * dt;
  Eigen::Matrix3d q;
  q << dt5 / 20, dt4 / 8, dt3 / 6, dt4 / 8, dt3 / 3, dt2 / 2, dt3 / 6, dt2 / 2, dt;
  return q_ * q;
}

namespace {

using AxisStates = Eigen::Matrix<double, 3, 2>;  // rows: position, velocity, acceleration; columns: x, y

void check_samples(std::span<const data::TrackSample> samples) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    if (!std::isfinite(s.t_s) || !std::isfinite(s.x_m) || !std::isfinite(s.y_m))
      throw InputError(fmt::format("track sample {}: non-finite value (t={}, x={}, y={})", i, s.t_s, s.x_m, s.y_m));
    if (i > 0 && !(s.t_s > samples[i - 1].t_s))
      throw InputError(
          fmt::format("track sample {}: timestamp {} does not increase (previous {})", i, s.t_s, samples[i - 1].t_s));
  }
}

}  // namespace

std::vector<KinematicState> smooth_track(std::span<const data::TrackSample> samples, const SmootherParams& params,
                                         SmoothingMode mode) {
  return smooth_track(samples, params, ConstantAccelerationModel(params.jerk_psd_m2ps5), mode);
}

std::vector<KinematicState> smooth_track(std::span<const data::TrackSample> samples, const SmootherParams& params,
                                         const MotionModel& model, SmoothingMode mode) {
  check_samples(samples);
  const std::size_t n = samples.size();
  std::vector<KinematicState> out(n);
  if (n == 0) return out;
  const double r = params.measurement_sigma_m * params.measurement_sigma_m;

  // Forward Kalman filter. The covariance does not depend on the measured values, so one 3x3 serves both axes.
  std::vector<AxisStates> predicted_x(n), filtered_x(n);
  std::vector<Eigen::Matrix3d> predicted_p(n), filtered_p(n), transitions(n);
  AxisStates x = AxisStates::Zero();
  x(0, 0) = samples[0].x_m;
  x(0, 1) = samples[0].y_m;
  Eigen::Matrix3d p = Eigen::Vector3d(r, params.initial_velocity_sigma_mps * params.initial_velocity_sigma_mps,
                                      params.initial_acceleration_sigma_mps2 * params.initial_acceleration_sigma_mps2)
                          .asDiagonal();
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) {
      const double dt = samples[k].t_s - samples[k - 1].t_s;
      transitions[k] = model.transition(dt);
      x = transitions[k] * x;
      p = transitions[k] * p * transitions[k].transpose() + model.process_noise(dt);
    }
    predicted_x[k] = x;
    predicted_p[k] = p;
    // Position-only measurement: H = [1 0 0].
    const double innovation_variance = p(0, 0) + r;
    const Eigen::Vector3d gain = p.col(0) / innovation_variance;
    const Eigen::RowVector2d innovation(samples[k].x_m - x(0, 0), samples[k].y_m - x(0, 1));
    x += gain * innovation;
    p -= gain * p.row(0);
    p = 0.5 * (p + p.transpose());  // keep it symmetric against round-off
    filtered_x[k] = x;
    filtered_p[k] = p;
  }

  // Rauch, Tung, Striebel 1965: backward pass over the stored filter results.
  if (mode == SmoothingMode::bidirectional) {
    for (std::size_t k = n - 1; k-- > 0;) {
      // C = P_f[k] F^T P_pred[k+1]^-1, computed as a solve (P_pred is symmetric positive definite).
      const Eigen::Matrix3d c = predicted_p[k + 1].llt().solve(transitions[k + 1] * filtered_p[k]).transpose();
      filtered_x[k] += c * (filtered_x[k + 1] - predicted_x[k + 1]);
      filtered_p[k] += c * (filtered_p[k + 1] - predicted_p[k + 1]) * c.transpose();
      filtered_p[k] = 0.5 * (filtered_p[k] + filtered_p[k].transpose());
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    KinematicState& s = out[k];
    s.t_s = samples[k].t_s;
    s.position = filtered_x[k].row(0).transpose();
    s.velocity = filtered_x[k].row(1).transpose();
    s.acceleration = filtered_x[k].row(2).transpose();
    s.axis_covariance = filtered_p[k];
  }
  return out;
}

}  // namespace actseq::labeler
