// Extent of a lane change: least-squares fit of a lateral move between two lane levels to lateral offsets.
#pragma once

#include <optional>
#include <span>

#include "actseq/labeler/params.hpp"

namespace actseq::labeler {

// The model: the vehicle's front moves as front(t) = from + (to - from) * g((t - start) / (end - start)), g = 0
// before the start and 1 after the end (g is the LateralProfile); the offsets are of its centre, which lags by the
// yaw: centre(t) = front(t) - yaw_lever * mean lateral speed * shape(t), where yaw_lever = (half length) / speed
// (the yaw of a car moving sideways at v_lat is about v_lat / v; one value per fit) and the shape (mean 1) rises
// and falls over the move (a car cannot yaw at once); plus white measurement noise. `from` and `to` are
// free around the two lane levels (Gaussian prior, lane_level_sigma_m: drivers keep a lane off its centre; the
// lateral speed in the yaw term uses the levels); start and end come from a coarse grid over the bounds, then a
// finer one around the best pair.
struct LateralFitProblem {
  std::span<const double> t_s;       // sample times, increasing
  std::span<const double> offset_m;  // lateral offset of each sample in one lane's frame
  double yaw_lever_s = 0;            // 0: no yaw (the offsets are of the front itself)
  double from_level_m = 0;
  double to_level_m = 0;
  double start_min_s = 0, start_max_s = 0;  // bounds of the start time
  double end_min_s = 0, end_max_s = 0;      // bounds of the end time
};

struct LateralFit {
  double start_s = 0;
  double end_s = 0;
  double from_m = 0;  // fitted levels
  double to_m = 0;
  double cost_nats = 0;  // negative log-likelihood (up to a constant), priors included
};

// nullopt if the bounds leave no (start, end) pair with a duration in [min, max] or there are no samples.
// noise_sigma_m is the measurement noise of the offsets.
std::optional<LateralFit> fit_lateral_move(const LateralFitProblem& problem, const ActionParams& params,
                                           double noise_sigma_m);
// The fitted front's lateral offset at time t: from_m before the start, to_m after the end, the profile between.
double fitted_offset(const LateralFit& fit, LateralProfile profile, double t_s);
// Cost of "keeps its lane": one level around `level_m` (same prior) for all samples; comparable with cost_nats.
double keep_lane_cost(std::span<const double> offset_m, double level_m, const ActionParams& params,
                      double noise_sigma_m);

}  // namespace actseq::labeler
