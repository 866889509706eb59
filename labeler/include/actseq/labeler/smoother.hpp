// Trajectory smoothing: Kalman filter with an optional Rauch-Tung-Striebel backward pass over (x, y) positions.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "actseq/data/track.hpp"
#include "actseq/labeler/params.hpp"
#include "actseq/map/geometry.hpp"

namespace actseq::labeler {

// Smoothed kinematic state of one sample. x and y are filtered as two independent axes that share one covariance
// (isotropic noise, same timestamps), so the covariance of either axis's (position, velocity, acceleration) is
// `axis_covariance`; the full 6x6 covariance is block diagonal with it twice.
struct KinematicState {
  double t_s = 0;
  geometry::Point position = geometry::Point::Zero();
  geometry::Point velocity = geometry::Point::Zero();
  geometry::Point acceleration = geometry::Point::Zero();
  Eigen::Matrix3d axis_covariance = Eigen::Matrix3d::Zero();

  double speed_mps() const { return velocity.norm(); }
  double position_sigma_m() const { return std::sqrt(axis_covariance(0, 0)); }
};

// One axis's motion model (state: position, velocity, acceleration): swappable, e.g. for a constant-velocity one.
class MotionModel {
 public:
  virtual ~MotionModel() = default;
  virtual Eigen::Matrix3d transition(double dt_s) const = 0;
  virtual Eigen::Matrix3d process_noise(double dt_s) const = 0;
};

// Constant acceleration driven by continuous white-noise jerk of spectral density q (Bar-Shalom et al. 2001, 6.2.3).
class ConstantAccelerationModel final : public MotionModel {
 public:
  explicit ConstantAccelerationModel(double jerk_psd_m2ps5) : q_(jerk_psd_m2ps5) {}
  Eigen::Matrix3d transition(double dt_s) const override;
  Eigen::Matrix3d process_noise(double dt_s) const override;

 private:
  double q_;
};

enum class SmoothingMode {
  bidirectional,  // forward filter + RTS backward pass: every sample informs every state (labeling)
  causal,         // forward filter only: a state depends on its own and earlier samples (model inputs)
};

// Samples must have finite coordinates and strictly increasing timestamps (InputError otherwise, naming the
// sample); any spacing works, gaps included. An empty span gives an empty result.
std::vector<KinematicState> smooth_track(std::span<const data::TrackSample> samples, const SmootherParams& params,
                                         SmoothingMode mode = SmoothingMode::bidirectional);
std::vector<KinematicState> smooth_track(std::span<const data::TrackSample> samples, const SmootherParams& params,
                                         const MotionModel& model, SmoothingMode mode);

}  // namespace actseq::labeler
