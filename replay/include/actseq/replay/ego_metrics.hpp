// How an ego drove in one run (issue #12's comparison of ego policies, issue #21's closed-loop benchmark): hard-braking
// events, the minimum time gap and time-to-collision to its leader, comfort (acceleration and jerk), collisions, travel
// time; computed from the per-step series a replay records.
#pragma once

#include <cstddef>
#include <optional>
#include <span>

namespace actseq::replay {

// The ego at one simulation step.
struct EgoSample {
  double t_s = 0;
  double speed_mps = 0;
  std::optional<double> leader_gap_m;      // bumper to bumper; nullopt without a leader in range
  std::optional<double> leader_speed_mps;  // the leader's speed (time-to-collision); nullopt without a leader
  bool colliding = false;                  // SUMO's collision check listed the ego at this step
};

struct EgoMetricsParams {
  double hard_braking_mps2 = 3.0;  // deceleration stronger than this is hard braking (accel < -3 m/s^2)
  // Time gaps (gap / speed) only count while the ego moves at least this fast: queued at a light, gap / speed is
  // meaningless.
  double moving_speed_mps = 2.0;
  double short_time_gap_s = 1.0;  // time spent below this time gap is reported too
  // After a cut-in the time gap is watched this long: the moment the gap is opened for (later, the simulator's own
  // car following sets the gap again).
  double after_cut_in_s = 3.0;
  // Time-to-collision (gap / closing speed, only while closing in) below this counts as a conflict, seconds.
  double ttc_threshold_s = 1.5;
  // Comfort bounds, as nuPlan's ego comfort metrics (longitudinal acceleration within [-4.05, 2.40] m/s^2, |jerk| at
  // most 4.13 m/s^3). Acceleration and jerk are taken over comfort_window_s (a 0.1 s difference of SUMO's speeds
  // jumps with every change of its Krauss driver's mind, which no passenger would feel).
  double comfort_max_accel_mps2 = 2.40;
  double comfort_max_decel_mps2 = 4.05;
  double comfort_max_jerk_mps3 = 4.13;
  double comfort_window_s = 0.5;

  void validate() const;  // ConfigError
};

struct EgoMetrics {
  // Maximal runs of consecutive steps with acceleration < -hard_braking_mps2: one long braking is one event.
  std::size_t hard_braking_events = 0;
  // Those of them that start from 1 s before to after_cut_in_s after a cut-in (SUMO's driver reacts to a car that has
  // begun to move over before the lane id flips): the braking a gap opening could spare.
  std::size_t hard_braking_at_cut_ins = 0;
  double strongest_deceleration_mps2 = 0;  // max over steps of -acceleration (0 if it never slows down)
  std::optional<double> min_time_gap_s;    // nullopt if it never had a leader while moving
  // The same over [t, t + after_cut_in_s] after each cut-in; nullopt without cut-ins (or not moving then).
  std::optional<double> min_time_gap_after_cut_in_s;
  double time_below_short_gap_s = 0;  // seconds moving with a time gap below short_time_gap_s
  // Of those, the seconds within [t, t + after_cut_in_s] of a cut-in (issue #21's primary metric of the gap opening:
  // 0 without cut-ins, so every run has one; a cut-in the ego invites counts against it).
  double time_below_short_gap_after_cut_in_s = 0;
  std::optional<double> min_ttc_s;  // nullopt if it never closed in on a leader
  double time_below_ttc_s = 0;      // seconds with a time-to-collision below ttc_threshold_s
  std::size_t ttc_conflicts = 0;    // maximal runs of such steps: one conflict each
  // Over comfort_window_s (see EgoMetricsParams): strongest acceleration, strongest |jerk|, and the seconds any
  // comfort bound was exceeded.
  double max_accel_mps2 = 0;
  double max_abs_jerk_mps3 = 0;
  double time_uncomfortable_s = 0;
  std::size_t collisions = 0;           // maximal runs of steps with the ego in SUMO's collision list
  std::optional<double> travel_time_s;  // first sample to arrival; nullopt if it did not arrive
  std::size_t samples = 0;
};

// Acceleration at step k is (v_k - v_{k-1}) / (t_k - t_{k-1}); a gap in time (the ego teleported, > 1.5 steps)
// starts a new series instead. The comfort acceleration at step k is (v_k - v_{k-w}) / (w steps), w the comfort window
// in steps, and the jerk its difference over the window too, both within one series. `samples` in increasing time;
// `arrived_s` is when the ego left the network; `cut_in_times_s` when a vehicle changed into the ego's lane in front of
// it.
EgoMetrics compute_ego_metrics(std::span<const EgoSample> samples, std::optional<double> arrived_s,
                               std::span<const double> cut_in_times_s = {}, const EgoMetricsParams& params = {});

}  // namespace actseq::replay
