// The replay ego's gap-opening controller (issue #12, "closing the loop"): when a neighbour ahead in an adjacent
// lane is expected to change into the ego's lane within the horizon, the ego slows down gently so that the gap is
// already open when the neighbour arrives; otherwise the simulator's own driver drives it.
//
// Pure logic on plain views of the traffic (no libsumo, no LibTorch); EgoController applies a decision to a
// sim::Simulator through change_speed / release_speed.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/map/geometry.hpp"
#include "actseq/sim/simulator.hpp"

namespace actseq::replay {

// Where the cut-in probabilities come from. `default_driver` never intervenes (SUMO's driver drives the ego);
// `prediction` uses the network's online predictions; `oracle` uses the lane changes that did happen (see
// LaneChangeTimeline for how the truth of a closed loop is approximated).
enum class EgoPolicy { default_driver, prediction, oracle };
inline constexpr std::array<EgoPolicy, 3> all_ego_policies = {EgoPolicy::default_driver, EgoPolicy::prediction,
                                                              EgoPolicy::oracle};
std::string_view to_string(EgoPolicy policy);                      // "default", "prediction", "oracle"
std::optional<EgoPolicy> parse_ego_policy(std::string_view text);  // the inverse of to_string

// How the ego acts on the outlook. `open` (issue #12): every step, slow for every neighbour expected to cut in, and
// let go as soon as nothing is expected (a gap it opened is then closed again, or filled by the next driver). `yield`
// (issue #21): slow only for a neighbour already closer than the target time gap, then commit to it and hold the
// opened gap (no speeding up) until that car is in the ego's lane, has gone, or horizon + 2 s have passed.
enum class GapDecision { open, yield };
std::string_view to_string(GapDecision decision);                      // "open", "yield"
std::optional<GapDecision> parse_gap_decision(std::string_view text);  // the inverse of to_string

// Parameters of the gap opening, with the ranges validate() accepts.
struct GapOpeningParams {
  GapDecision decision = GapDecision::open;
  // A neighbour's probability of changing into the ego's lane within the horizon that makes the ego react, [0.05, 1].
  double cut_in_threshold = 0.5;
  // How far ahead a cut-in counts, seconds, (0, 3] (the predictions cover 3 s).
  double horizon_s = 3.0;
  // Time gap (gap / ego speed) the ego wants to the neighbour once it is in the lane, seconds, [0.5, 4].
  double target_time_gap_s = 1.8;
  // Strongest deceleration the controller asks for, m/s^2, [0.3, 3]: gentle, below the -3 m/s^2 of hard braking.
  double max_decel_mps2 = 1.5;
  // Neighbours whose rear bumper is at most this far ahead of the ego's front bumper are considered, metres, [5, 150].
  double max_gap_ahead_m = 50.0;
  // Neighbours whose front bumper is up to this far behind the ego's are considered too, metres, [0, 30]: a merging car
  // beside the ego, faster than it, cuts in once it is ahead (0: only neighbours already ahead, the issue #12 study).
  double max_behind_m = 0.0;
  // Also neighbours beside the ego by position alone, on another edge or a junction lane (a ramp car about to enter
  // the acceleration lane beside the ego, either of them still inside the merge junction): one lane width to the
  // side (1.6-4.8 m between the front bumpers), heading within 30 degrees. false: same edge, lane index +-1 only.
  bool geometric_adjacency = false;

  void validate() const;  // throws ConfigError naming the parameter and its range
};

// The ego as the controller sees it (SUMO conventions for positions: front bumper, see sim::VehicleState).
struct EgoView {
  std::string road_id;  // SUMO edge id; starting with ':' inside a junction
  int lane_index = 0;   // 0 = rightmost lane of the edge
  geometry::Point front_m = geometry::Point::Zero();
  double heading_rad = 0;  // math convention
  double speed_mps = 0;
};

struct NeighbourView {
  std::string id;
  std::string road_id;
  int lane_index = 0;
  geometry::Point front_m = geometry::Point::Zero();
  double length_m = 5.0;
  double speed_mps = 0;
  double heading_rad = 0;  // math convention (geometric adjacency)
};

// A neighbour's chance of starting or being in a lane change to either side within the horizon.
struct LaneChangeOutlook {
  double change_left = 0;
  double change_right = 0;
};

struct NeighbourOutlook {
  NeighbourView neighbour;
  LaneChangeOutlook outlook;
};

enum class Side { left, right };

// A neighbour in a lane next to the ego's, ahead of it: on which side, and its rear bumper's distance ahead of the
// ego's front bumper along the ego's heading (negative while the two overlap).
struct AdjacentAhead {
  Side side = Side::left;
  double gap_m = 0;
};

// Adjacency by SUMO lane index on the same edge (the lane graph's left/right neighbours of a SUMO net); nothing while
// either vehicle is inside a junction, unless params.geometric_adjacency (then by position, see there). "Ahead": the
// neighbour's front bumper is ahead of the ego's (or at most params.max_behind_m behind it) and its rear bumper at most
// params.max_gap_ahead_m ahead.
std::optional<AdjacentAhead> adjacent_ahead(const EgoView& ego, const NeighbourView& neighbour,
                                            const GapOpeningParams& params);

// The probability that matters for the ego: a change toward the ego's lane (a neighbour on the left changing right).
double cut_in_probability(const LaneChangeOutlook& outlook, Side neighbour_side);

struct GapOpeningDecision {
  std::optional<double> target_speed_mps;  // nullopt: leave the ego to the simulator's driver
  double duration_s = 0;                   // of the speed ramp to the target
  std::string cause_id;                    // the neighbour the gap is opened for
  double cut_in_probability = 0;           // its probability
};

// For every neighbour adjacent and ahead with cut-in probability >= threshold: the speed v* the ego ramps down to
// (linearly, over the horizon h) so that, with both at constant speed otherwise, the gap at the end of the horizon is
// the target time gap T at v*:  gap + h (v_n - (v_e + v*) / 2) = T v*,  i.e.
//   v* = (gap + h (v_n - v_e / 2)) / (T + h / 2),
// clamped to [max(0, v_e - max_decel h), v_e]. The lowest v* over the neighbours wins; when v* >= v_e (the gap
// opens by itself) there is no intervention. The ramp lasts (v_e - v*) / max_decel.
GapOpeningDecision decide_gap_opening(const EgoView& ego, std::span<const NeighbourOutlook> neighbours,
                                      const GapOpeningParams& params);

// True when the neighbour is in the ego's lane ahead of it: same edge and lane index, front bumper ahead (with
// params.geometric_adjacency also by position: less than half a lane to the side, heading within 30 degrees).
bool in_lane_ahead(const EgoView& ego, const NeighbourView& neighbour, const GapOpeningParams& params);

// GapDecision::yield: the gap opening with a memory. It starts for a neighbour adjacent and ahead (as
// decide_gap_opening) with cut-in probability >= threshold whose bumper gap is already below target_time_gap_s * v_e
// and for which decide_gap_opening's v* < v_e; it then keeps the ego at min(v*, v_e) for that neighbour alone,
// whatever its later outlook, and ends when the neighbour is in the ego's lane ahead (the cut-in happened: SUMO's
// car following takes over with the opened gap), is no longer adjacent and ahead, or after horizon_s + 2 s.
class CutInYield {
 public:
  explicit CutInYield(const GapOpeningParams& params);

  GapOpeningDecision decide(const EgoView& ego, std::span<const NeighbourOutlook> neighbours, double now_s);
  bool committed() const { return commitment_.has_value(); }

 private:
  struct Commitment {
    std::string cause_id;
    double since_s = 0;
    double cut_in_probability = 0;
  };
  GapOpeningParams params_;
  std::optional<Commitment> commitment_;
};

// Max over the predicted steps that lie in [now, now + horizon] of p(change left) and p(change right). Step k of a
// prediction made at made_at_s is the action at made_at_s + (k + 1) * step_s (step 0 is 0.1 s after t0).
LaneChangeOutlook outlook_from_prediction(std::span<const std::array<float, data::action_count>> steps,
                                          double made_at_s, double now_s, double horizon_s, double step_s = 0.1);

// One lane change of one vehicle: from the first step with lateral speed != 0 to the last (sim::GroundTruth's rule).
struct LaneChangeEvent {
  std::string vehicle_id;
  double start_s = 0;
  double end_s = 0;
  Side direction = Side::left;
};

// The oracle's truth. In a closed loop the future depends on the ego, so the oracle cannot know "what will happen":
// it knows what happened in a reference pass of the same scenario and seed driven by the default ego, and treats a
// vehicle as cutting in (probability 1) while one of its reference lane changes overlaps [now, now + horizon].
// SUMO is deterministic, so both passes are identical until the oracle ego first deviates; afterwards the reference
// drifts from what the traffic around the ego does (measured: EgoRunReport counts the oracle's interventions whose
// neighbour never changed lanes).
class LaneChangeTimeline {
 public:
  LaneChangeTimeline() = default;
  explicit LaneChangeTimeline(std::vector<LaneChangeEvent> events);

  LaneChangeOutlook outlook(const std::string& vehicle_id, double now_s, double horizon_s) const;
  const std::vector<LaneChangeEvent>& events() const { return events_; }
  // True if the vehicle has a lane change overlapping [from_s, to_s].
  bool changes_lanes(const std::string& vehicle_id, double from_s, double to_s) const;

 private:
  std::vector<LaneChangeEvent> events_;  // sorted by vehicle id, then start
};

// Builds a LaneChangeTimeline from the lateral speeds of every vehicle, one call per simulation step.
class LaneChangeRecorder {
 public:
  void observe(double time_s, const std::string& vehicle_id, double lateral_speed_mps);
  // Closes maneuvers still running at the end.
  LaneChangeTimeline finish() &&;

 private:
  struct Open {
    double start_s = 0;
    double last_s = 0;
    Side direction = Side::left;
  };
  std::vector<LaneChangeEvent> done_;
  std::vector<std::pair<std::string, Open>> open_;  // small: the vehicles changing lanes right now
};

// lane_changes.csv: VEHICLE_ID,START_S,END_S,DIRECTION (left|right); the oracle pass reads the reference pass's.
std::string format_lane_changes_csv(const LaneChangeTimeline& timeline);
// Throws InputError naming the file and line.
LaneChangeTimeline parse_lane_changes_csv(std::string_view text, const std::string& source);

// The ego's view, read from the simulator (MissingIdError when it is not on the road).
EgoView observe_ego(const sim::Simulator& simulator, const std::string& ego_id);

// Applies decisions to the ego: change_speed while a gap is being opened, release_speed once, when it ends.
class EgoController {
 public:
  explicit EgoController(const GapOpeningParams& params);

  void apply(sim::Simulator& simulator, const std::string& ego_id, const GapOpeningDecision& decision);
  const GapOpeningParams& params() const { return params_; }
  bool intervening() const { return intervening_; }
  std::size_t interventions() const { return interventions_; }  // times a gap opening started
  std::size_t steps_intervening() const { return steps_intervening_; }

 private:
  GapOpeningParams params_;
  bool intervening_ = false;
  std::size_t interventions_ = 0;
  std::size_t steps_intervening_ = 0;
};

}  // namespace actseq::replay
