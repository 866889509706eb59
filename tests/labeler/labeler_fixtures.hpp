// Maps and synthetic 10 Hz trajectories for the labeler tests (maps drawn in ASCII where they are defined).
#pragma once

#include <functional>
#include <random>
#include <string>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/track.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::test {

// The message of the ConfigError that f throws, or "(no ConfigError)" when it throws none.
std::string config_error(const std::function<void()>& f);

// A curved road: a 90-degree left bend of radius 60 m between two straights, as three lanes in a row.
//
//                     | c2 (north, x = 60)
//                     ^
//                   _/   bend (radius 60 m, centre (0, 60))
//   c0 =========== /
//   (-100,0)    (0,0)
map::LaneGraph curved_road();

// A two-lane approach to a T-junction: the left lane (L0 -> L1) feeds a left turn, the right lane (R0 -> R1)
// goes straight on. Lane width 3.5 m; left is +y.
//
//                              | T_out (north, x = 106.75)
//                              ^
//                             /  LT (left turn, radius 6.75 m)
//   y=3.5  L0 ========> L1 ==/        (L1 ends at x = 100)
//   y=0.0  R0 ========> R1 ==========> R2 (x 100 .. 200)
//          x=0        x=50   x=100
map::LaneGraph two_lane_turn_approach();

// The front bumper's signed lateral offset from the driven lanes over time (positive to the left) and the yaw of
// the car against the lane direction (positive = turned left) at a given speed.
struct LateralMotion {
  std::function<double(double t_s)> offset_m;
  std::function<double(double t_s, double speed_mps)> yaw_rad;
};
LateralMotion keep_lane();
LateralMotion fixed_offset(double offset_m);
// SUMO's continuous lane change: the front moves from `from` by `width` at constant lateral speed from t0 to
// t0 + duration while the yaw rises linearly to 10 degrees at mid-move and back.
LateralMotion ramp_lane_change(double t0_s, double duration_s, double width_m, double from_m = 0.0);
// Cosine S-curve (zero lateral speed at both ends), yawed by atan(lateral speed / speed).
LateralMotion cosine_lane_change(double t0_s, double duration_s, double width_m);

// The front bumper drives along the lanes (as SUMO reports vehicles); the samples are of the vehicle's centre,
// half_length_m behind it along its heading (lane direction + yaw), as the recordings hold.
struct DriveSpec {
  std::vector<std::string> lanes;  // lane ids followed in order (successors); the centerlines are joined
  double start_s_m = 0;            // the front's arc length along the joined centerline at t = 0
  double speed_mps = 10;
  double duration_s = 5;
  double rate_hz = 10;
  double t0_s = 1000.0;  // timestamp of the first sample
  LateralMotion lateral = keep_lane();
  double half_length_m = 2.5;  // a 5 m car, SUMO's default
};

// Samples of a vehicle driving `spec` (noise-free), id "car", type AGENT.
data::Track drive(const map::LaneGraph& graph, const DriveSpec& spec);
// The same samples with Gaussian noise of sigma_m on each coordinate (seeded: reproducible).
data::Track with_noise(data::Track track, double sigma_m, unsigned seed);
// Drops the samples with t in [from_s, to_s).
data::Track with_gap(data::Track track, double from_s, double to_s);

// Per-step truth of a lane change over [t0, t0 + duration): the step whose interval from the previous sample
// has its middle inside the move (the labeler's convention), else `otherwise`. The move is the front's, not delayed
// to the centre: as in the SUMO truth (lateral speed != 0), whose centre moves sideways with the front.
std::vector<data::Action> truth_with_lane_change(const data::Track& track, double t0_s, double duration_s,
                                                 data::Action change, data::Action otherwise = data::Action::cruise);

// Index of the first and last step with the given action, -1 if none.
int first_step(const std::vector<data::Action>& actions, data::Action a);
int last_step(const std::vector<data::Action>& actions, data::Action a);

}  // namespace actseq::test
