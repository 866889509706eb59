// Ego metrics from per-step speed and gap series.
#include "actseq/replay/ego_metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "actseq/core/error.hpp"

namespace actseq::replay {

void EgoMetricsParams::validate() const {
  if (!(hard_braking_mps2 > 0) || !std::isfinite(hard_braking_mps2))
    throw ConfigError(fmt::format("ego metrics: hard_braking_mps2 = {} must be > 0", hard_braking_mps2));
  if (!(moving_speed_mps > 0) || !std::isfinite(moving_speed_mps))
    throw ConfigError(fmt::format("ego metrics: moving_speed_mps = {} must be > 0", moving_speed_mps));
  if (!(short_time_gap_s > 0) || !std::isfinite(short_time_gap_s))
    throw ConfigError(fmt::format("ego metrics: short_time_gap_s = {} must be > 0", short_time_gap_s));
  if (!(after_cut_in_s > 0) || !std::isfinite(after_cut_in_s))
    throw ConfigError(fmt::format("ego metrics: after_cut_in_s = {} must be > 0", after_cut_in_s));
  const std::pair<const char*, double> positive[] = {{"ttc_threshold_s", ttc_threshold_s},
                                                     {"comfort_max_accel_mps2", comfort_max_accel_mps2},
                                                     {"comfort_max_decel_mps2", comfort_max_decel_mps2},
                                                     {"comfort_max_jerk_mps3", comfort_max_jerk_mps3},
                                                     {"comfort_window_s", comfort_window_s}};
  for (const auto& [name, value] : positive)
    if (!(value > 0) || !std::isfinite(value))
      throw ConfigError(fmt::format("ego metrics: {} = {} must be > 0", name, value));
}

EgoMetrics compute_ego_metrics(std::span<const EgoSample> samples, std::optional<double> arrived_s,
                               std::span<const double> cut_in_times_s, const EgoMetricsParams& params) {
  params.validate();
  EgoMetrics m;
  m.samples = samples.size();
  if (samples.empty()) return m;

  // The usual step, to tell a step from a gap in the series.
  double step_s = 0;
  for (std::size_t k = 1; k < samples.size(); ++k) {
    const double dt = samples[k].t_s - samples[k - 1].t_s;
    if (dt <= 0) throw InputError(fmt::format("ego metrics: sample times must increase (t = {})", samples[k].t_s));
    step_s = step_s == 0 ? dt : std::min(step_s, dt);
  }

  // The comfort window in steps (at least one); a single sample has no step and no acceleration to judge.
  const std::size_t window = step_s > 0
                                 ? static_cast<std::size_t>(std::max(1.0, std::round(params.comfort_window_s / step_s)))
                                 : samples.size();
  std::vector<double> comfort_accel(samples.size(), 0.0);  // valid from series_start + window on

  bool braking = false;
  bool below_ttc = false;
  bool colliding = false;
  std::size_t series_start = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const EgoSample& s = samples[k];
    if (s.colliding && !colliding) ++m.collisions;
    colliding = s.colliding;
    if (k > 0) {
      const double dt = s.t_s - samples[k - 1].t_s;
      if (dt > 1.5 * step_s) {
        braking = false;  // a new series: no acceleration across the gap
        series_start = k;
        below_ttc = false;
      } else {
        const double accel = (s.speed_mps - samples[k - 1].speed_mps) / dt;
        m.strongest_deceleration_mps2 = std::max(m.strongest_deceleration_mps2, -accel);
        const bool hard = accel < -params.hard_braking_mps2;
        if (hard && !braking) {
          ++m.hard_braking_events;
          const bool at_cut_in = std::any_of(cut_in_times_s.begin(), cut_in_times_s.end(), [&](double t) {
            return s.t_s >= t - 1.0 - 1e-9 && s.t_s <= t + params.after_cut_in_s + 1e-9;
          });
          if (at_cut_in) ++m.hard_braking_at_cut_ins;
        }
        braking = hard;
      }
    }
    if (k >= series_start + window) {
      const EgoSample& before = samples[k - window];
      comfort_accel[k] = (s.speed_mps - before.speed_mps) / (s.t_s - before.t_s);
      m.max_accel_mps2 = std::max(m.max_accel_mps2, comfort_accel[k]);
      double jerk = 0;
      if (k >= series_start + 2 * window) {
        jerk = (comfort_accel[k] - comfort_accel[k - window]) / (s.t_s - before.t_s);
        m.max_abs_jerk_mps3 = std::max(m.max_abs_jerk_mps3, std::abs(jerk));
      }
      if (comfort_accel[k] > params.comfort_max_accel_mps2 || comfort_accel[k] < -params.comfort_max_decel_mps2 ||
          std::abs(jerk) > params.comfort_max_jerk_mps3)
        m.time_uncomfortable_s += step_s;
    }
    // Time-to-collision only while closing in on the leader (otherwise it is infinite).
    bool ttc_short = false;
    if (s.leader_gap_m && s.leader_speed_mps && s.speed_mps > *s.leader_speed_mps + 1e-6) {
      const double ttc_s = std::max(0.0, *s.leader_gap_m) / (s.speed_mps - *s.leader_speed_mps);
      m.min_ttc_s = std::min(m.min_ttc_s.value_or(ttc_s), ttc_s);
      ttc_short = ttc_s < params.ttc_threshold_s;
    }
    if (ttc_short) {
      m.time_below_ttc_s += step_s;
      if (!below_ttc) ++m.ttc_conflicts;
    }
    below_ttc = ttc_short;
    if (s.leader_gap_m && s.speed_mps >= params.moving_speed_mps) {
      const double time_gap_s = std::max(0.0, *s.leader_gap_m) / s.speed_mps;
      m.min_time_gap_s = std::min(m.min_time_gap_s.value_or(time_gap_s), time_gap_s);
      if (time_gap_s < params.short_time_gap_s) m.time_below_short_gap_s += step_s;
      const bool after_cut_in = std::any_of(cut_in_times_s.begin(), cut_in_times_s.end(), [&](double t) {
        return s.t_s >= t - 1e-9 && s.t_s <= t + params.after_cut_in_s + 1e-9;
      });
      if (after_cut_in) {
        m.min_time_gap_after_cut_in_s = std::min(m.min_time_gap_after_cut_in_s.value_or(time_gap_s), time_gap_s);
        if (time_gap_s < params.short_time_gap_s) m.time_below_short_gap_after_cut_in_s += step_s;
      }
    }
  }
  if (arrived_s) m.travel_time_s = *arrived_s - samples.front().t_s;
  return m;
}

}  // namespace actseq::replay
