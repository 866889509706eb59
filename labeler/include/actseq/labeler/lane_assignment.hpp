// Lane assignment: an HMM whose hidden states are the lanes near each smoothed position, solved by Viterbi.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "actseq/labeler/not_labelable.hpp"
#include "actseq/labeler/params.hpp"
#include "actseq/labeler/smoother.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::labeler {

// How the lane of one step follows from the lane of the step before.
enum class TransitionKind : unsigned char {
  stay,
  successor,
  predecessor,
  left_neighbour,
  right_neighbour,
  successor_of_successor,       // two links: a short lane skipped
  left_neighbour_of_successor,  // two links: a lane change into the neighbour of the successor
  right_neighbour_of_successor,
  successor_of_left_neighbour,  // two links: a lane change whose new lane begins right there
  successor_of_right_neighbour,
  unconnected,  // the paper's alpha: no such edge in the graph
};
std::string_view to_string(TransitionKind kind);
// +1 for a change to the left, -1 to the right, 0 for no lane change.
int lane_change_side(TransitionKind kind);

// One way of getting from lane a to lane b in one step.
struct TransitionOption {
  TransitionKind kind = TransitionKind::unconnected;
  double log_weight = 0;
  double skipped_length_m = 0;  // length of the lane jumped over (two links), else 0
};

// The direct relation (possibly `unconnected`) and, when the direct one is unconnected, the best two-link path.
struct TransitionOptions {
  TransitionOption direct;
  std::optional<TransitionOption> two_hops;
};

// Transition weights from the lane graph (paper sec. III-B): swappable.
class TransitionModel {
 public:
  virtual ~TransitionModel() = default;
  virtual TransitionOptions options(const map::LaneGraph& graph, map::LaneIndex from, map::LaneIndex to) const = 0;
};

// Emission log-probability of a smoothed state on a lane, given the state's projection onto it: swappable.
class EmissionModel {
 public:
  virtual ~EmissionModel() = default;
  virtual double log_probability(const geometry::Projection& on_lane, const KinematicState& state) const = 0;
};

// The paper's weights: stay, successor, predecessor, neighbour, alpha; two-link paths at the product.
class GraphTransitionModel final : public TransitionModel {
 public:
  explicit GraphTransitionModel(const LaneAssignmentParams& params);
  TransitionOptions options(const map::LaneGraph& graph, map::LaneIndex from, map::LaneIndex to) const override;

 private:
  double log_stay_, log_successor_, log_predecessor_, log_neighbour_, log_unconnected_;
  bool allow_two_hops_;
};

// How the emission falls off with the distance d to the centerline (sigma = lanes.lateral_sigma_m).
enum class LateralShape {
  gaussian,  // -0.5 (d / sigma)^2: the paper's
  laplace,   // -d / sigma: heavier tails, so a vehicle far off its lane's centre for a while costs less
};

// Gaussian (or Laplace) on the distance to the centerline (beyond-end distance included) plus, optionally, heading
// agreement kappa * (cos(dheading) - 1) weighted by a speed ramp: -0.5 (d / sigma)^2 + w(v) kappa (cos - 1).
class LateralHeadingEmission final : public EmissionModel {
 public:
  explicit LateralHeadingEmission(const LaneAssignmentParams& params, LateralShape shape = LateralShape::gaussian);
  double log_probability(const geometry::Projection& on_lane, const KinematicState& state) const override;

 private:
  LateralShape shape_;
  double inverse_sigma_;
  double inverse_variance_;
  LaneAssignmentParams params_;
};

// 0 below heading_min_speed_mps, 1 above heading_full_speed_mps, linear between: how far a smoothed velocity's
// direction can be trusted.
double direction_weight(double speed_mps, const LaneAssignmentParams& params);
// Where the lane of each step is looked up: the smoothed position when lookahead_m = 0 (the default: lanes of the
// centre); else lookahead_m further along the smoothed path (e.g. the vehicle's front, which follows the path
// ahead of the centre, in curves too) if the vehicle gets there within
// lookahead_max_time_s; else (slow, or at the end of the track) lookahead_m along the velocity, scaled by
// direction_weight.
std::vector<geometry::Point> lane_query_points(std::span<const KinematicState> states,
                                               const LaneAssignmentParams& params);

// What the connected fallback of assign_lanes found for a track whose best path needs the paper's alpha.
struct ConnectedFallback {
  bool accepted = false;  // the path is the best fully connected one, within the bounds of LaneAssignmentParams
  // Log-likelihood of the best path minus the best connected one's (>= 0; infinite when there is none).
  double log_likelihood_gap_nats = 0;
  std::string detail;  // what the best connected path does: "the best connected path strays 2.8 m outside ..."
};

// The lane of every step and why the path is what it is.
struct LanePath {
  std::vector<map::LaneIndex> lanes;        // one per step
  std::vector<TransitionKind> transitions;  // into each step (step 0: stay)
  std::vector<double> confidence;           // see assign_lanes
  std::vector<unsigned> candidates;         // hidden states per step (after off-map bridging)
  std::vector<bool> off_map;                // step had no lane within the radius (bridged)
  std::vector<double> distance_m;           // lane query point's distance to its lane (0 on bridged steps)
  std::vector<double> lane_heading_rad;     // the lane's heading there (0 on bridged steps)
  // Set when the best path had an unconnected transition and the fallback ran (lanes.connected_fallback).
  std::optional<ConnectedFallback> connected_fallback;
};

// A stretch of steps [first, last] where the path drives against its lanes: the smoothed velocity, at
// lanes.heading_full_speed_mps or faster (its direction can be trusted), points more than 90 degrees off the
// lane's heading at every step, for at least lanes.wrong_way_min_s (t[last] - t[first]). Bridged steps end a
// stretch. The first such stretch, or nullopt (always when wrong_way_min_s = 0).
struct AgainstLane {
  std::size_t first = 0, last = 0;
};
std::optional<AgainstLane> first_stretch_against_lanes(const LanePath& path, std::span<const KinematicState> states,
                                                       const LaneAssignmentParams& params);

// Viterbi over the lanes within params.candidate_radius_m of each step's lane_query_point (log domain), plus a scaled
// forward-backward pass whose posterior gives the confidence of a step: the posterior probability of the chosen
// lane together with its direct successors and predecessors (at a lane joint both cover the same place, so the
// split between them is no doubt about where the vehicle is). Steps with no lane nearby: runs of at most
// params.max_off_map_steps copy the candidate set of the step before (after, at the start) with stay-only
// transitions and no evidence; a longer run (or no lane near any step) is off_map, no states too_few_samples.
// A run of N standing steps (smoothed speed below params.standing_speed_mps) has its emissions weighted 1 / N: one
// observation, however long the vehicle stands.
// Connected fallback (lanes.connected_fallback; issue 9): when the best path has an unconnected transition, Viterbi
// runs again over the same lattice with the unconnected transitions forbidden (two-link options stay; lane changes
// into or out of a junction lane are forbidden too: across parallel turn lanes a corner cut is no lane change), and
// its path replaces the best one when it stays within the bounds: on no step is the query point more than
// lanes.connected_max_outside_m outside its lane (beyond half its width), nor outside it for longer than
// lanes.connected_max_outside_s in a row, and no step drives against its lane (as in first_stretch_against_lanes,
// however briefly). Its confidence then comes from the posteriors without alpha. Otherwise the best path is
// returned, unconnected transition included (the caller decides; see label_track), with what the connected one did
// in connected_fallback. Three stages: the lattice (candidates, emissions, transition weights), Viterbi,
// forward-backward posteriors; the fallback redoes the weights and both passes, only for tracks whose best path
// needs alpha.
std::variant<LanePath, NotLabelable> assign_lanes(const map::LaneGraph& graph, std::span<const KinematicState> states,
                                                  const LaneAssignmentParams& params, const EmissionModel& emission,
                                                  const TransitionModel& transitions);
// With the models params names (make_lane_models).
std::variant<LanePath, NotLabelable> assign_lanes(const map::LaneGraph& graph, std::span<const KinematicState> states,
                                                  const LaneAssignmentParams& params);

}  // namespace actseq::labeler
