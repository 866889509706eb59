// Action extraction: per-step actions from the lane path, turn annotations and the lateral motion (paper sec. III-C).
#pragma once

#include <span>
#include <string>
#include <variant>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/track.hpp"
#include "actseq/labeler/lane_assignment.hpp"
#include "actseq/labeler/not_labelable.hpp"
#include "actseq/labeler/params.hpp"
#include "actseq/labeler/smoother.hpp"

namespace actseq::labeler {

// One lane change found in a track.
struct LaneChange {
  int side = 0;                            // +1 left, -1 right
  std::optional<std::size_t> switch_step;  // step whose lane is the new one; nullopt for a change cut by the track's
                                           // start or end that never crosses into the new lane inside it
  double start_s = 0;                      // fitted start and end of the lateral move (may lie outside the track)
  double end_s = 0;
  double gain_nats = 0;  // partial changes: log-likelihood ratio against keeping the lane
};

struct ExtractedActions {
  std::vector<data::Action> actions;  // one per step
  std::vector<LaneChange> lane_changes;
};

// The rules:
// - A path with an unconnected transition (the paper's alpha) or on a u-turn lane is not labelable.
// - Turns: a step whose lane has TurnDirection left / right is tl / tr, unless it is part of a lane change
//   (lateral motion wins, as in the SUMO truth of DESIGN.md), and only where the turn is backed by what the vehicle
//   covers (issue 9): its run of steps on turn lanes of that side covers a whole turn lane, or the covered part of
//   the lanes or the vehicle's own yaw turns that way by actions.turn_min_heading_deg, or the vehicle covers less
//   than actions.turn_min_run_m of it (too little to judge: the lanes' label stays). A track seen first on a turn
//   lane's straight tail, or last on its straight head, is cruise there.
// - Lane changes: every transition with a neighbour link (direct or two links) is one. Its extent is the fitted
//   lateral move (fit_lateral_move) between the old lane's level and the new one's, over the raw positions'
//   offsets, with the move straddling the switch and the data limited to halfway to the next switch. The move is
//   the front's: the centre's lag by the yaw (actions.yaw_lag_half_length_m) is part of the fit's model.
//   A step is labelled when the middle of the interval from the sample before lies inside the move, which is how
//   a per-step truth of "lateral speed != 0" reads.
// - A lane change cut by the track's start (the vehicle arrives from a neighbour lane) or end (it heads for one)
//   has no switch; it is labelled where the track starts or ends off its lane's centre (partial_min_offset_m,
//   smoothed) towards an existing neighbour, moving sideways the right way (smoothed), and the fit of the move
//   beats "keeps its lane" by
//   partial_min_gain_nats at a lateral speed of at least min_lateral_speed_mps. And it must leave the lane, not
//   wander in it: the fitted move's part inside the track covers partial_min_share of the distance between the
//   lane centres (partial_bend_min_share where the lane bends towards the offset's side: corner cutting).
// - A vehicle that barely moves needs no rule of its own: it keeps its lane (cruise), unless it moves sideways
//   into the next lane (SUMO lets queued cars change lanes at walking pace), which is a lane change.
std::variant<ExtractedActions, NotLabelable> extract_actions(const map::LaneGraph& graph,
                                                             std::span<const data::TrackSample> samples,
                                                             std::span<const KinematicState> states,
                                                             const LanePath& path, const LabelerParams& params);

}  // namespace actseq::labeler
