// The labeler: smooth -> assign lanes -> extract actions, for one track or a whole scene (paper sec. III).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/track.hpp"
#include "actseq/labeler/actions.hpp"
#include "actseq/labeler/lane_assignment.hpp"
#include "actseq/labeler/not_labelable.hpp"
#include "actseq/labeler/params.hpp"
#include "actseq/labeler/smoother.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::labeler {

struct LabeledStep {
  KinematicState state;                // smoothed
  std::optional<map::LaneIndex> lane;  // the HMM's lane (kept for unlabelable tracks too, as a diagnostic)
  std::optional<data::Action> action;  // empty on an unlabelable track: no guesses
  double confidence = 0;               // LanePath::confidence (0 where there is no lane)
};

// Where a track that leaves the log map's crop edge was cut (track.label_on_map_part): steps [first_step, end_step)
// are labelled as a track of their own; the cut_at_start steps before them and the cut_at_end steps after them have
// no lane and no action.
struct MapCut {
  std::size_t first_step = 0;
  std::size_t end_step = 0;  // one past the last labelled step
  std::size_t cut_at_start = 0;
  std::size_t cut_at_end = 0;
  // For people: "labelled the part on the map, steps 0-104 of 131 (t=1000.00-1010.40 s); cut 26 steps at the end
  // (no lane within 5 m)"
  std::string detail;
};

struct TrackLabels {
  std::string track_id;
  data::ObjectType type = data::ObjectType::others;
  bool labelable = false;
  std::optional<NotLabelableReason> reason;  // why not labelable (nullopt when labelable): what tables count
  std::string reason_detail;                 // the same for people, with ids and times (empty when labelable)
  std::vector<LabeledStep> steps;            // one per sample; empty when the samples could not be smoothed
  std::vector<data::Action> ordered;  // ordered sequence (c, ll, c) of the labelled steps; empty when not labelable
  std::optional<MapCut> map_cut;      // set on a labelable track whose off-map start and/or end was cut
  std::vector<LaneChange> lane_changes;
  std::size_t hmm_states = 0;      // candidate lanes summed over the steps (HMM size)
  std::size_t max_hmm_states = 0;  // largest candidate set of one step
};

// Labelable with an action on every step: what a consumer that needs every step labelled (a dataset window, a
// labeler check) takes; false on a track whose off-map start or end was cut (map_cut).
bool every_step_labelled(const TrackLabels& labels);

// Never throws on bad samples: too few samples (< track.min_samples), too short (< track.min_duration_s),
// non-finite values or non-increasing timestamps, off the map, an unconnected or u-turn path all give
// labelable = false and a reason; with track.label_on_map_part, a track off the map only at its start and/or end
// (longer than lanes.max_off_map_steps) gets the labels of its part on the map and a map_cut. `params` must be valid
// (validate()). The HMM's emission and transition models are the ones params.lanes names (make_lane_models; by
// default the paper's LateralHeadingEmission and GraphTransitionModel) unless given.
TrackLabels label_track(const map::LaneGraph& graph, const data::Track& track, const LabelerParams& params);
TrackLabels label_track(const map::LaneGraph& graph, const data::Track& track, const LabelerParams& params,
                        const EmissionModel& emission, const TransitionModel& transitions);

enum class AgentSelection {
  focal,  // the AGENT track only (InputError if the scene has none)
  all,    // every track with at least track.min_duration_s of samples
};

// Indices into scene.tracks of the tracks `agents` selects, in scene order (InputError: focal and no AGENT).
std::vector<std::size_t> select_tracks(const data::Scene& scene, const LabelerParams& params, AgentSelection agents);

// Labels the selected tracks of a scene in parallel on `threads` threads (0: all cores); the result is in scene
// order and identical for any thread count.
std::vector<TrackLabels> label_scene(const map::LaneGraph& graph, const data::Scene& scene, const LabelerParams& params,
                                     AgentSelection agents, unsigned threads = 0);

}  // namespace actseq::labeler
