// Ego metrics from per-step speed and gap series.
#include "actseq/replay/ego_metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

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

  bool braking = false;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const EgoSample& s = samples[k];
    if (k > 0) {
      const double dt = s.t_s - samples[k - 1].t_s;
      if (dt > 1.5 * step_s) {
        braking = false;  // a new series: no acceleration across the gap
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
    if (s.leader_gap_m && s.speed_mps >= params.moving_speed_mps) {
      const double time_gap_s = std::max(0.0, *s.leader_gap_m) / s.speed_mps;
      m.min_time_gap_s = std::min(m.min_time_gap_s.value_or(time_gap_s), time_gap_s);
      if (time_gap_s < params.short_time_gap_s) m.time_below_short_gap_s += step_s;
      const bool after_cut_in = std::any_of(cut_in_times_s.begin(), cut_in_times_s.end(), [&](double t) {
        return s.t_s >= t - 1e-9 && s.t_s <= t + params.after_cut_in_s + 1e-9;
      });
      if (after_cut_in)
        m.min_time_gap_after_cut_in_s = std::min(m.min_time_gap_after_cut_in_s.value_or(time_gap_s), time_gap_s);
    }
  }
  if (arrived_s) m.travel_time_s = *arrived_s - samples.front().t_s;
  return m;
}

}  // namespace actseq::replay
