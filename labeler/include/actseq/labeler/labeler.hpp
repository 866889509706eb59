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

struct TrackLabels {
  std::string track_id;
  data::ObjectType type = data::ObjectType::others;
  bool labelable = false;
  std::optional<NotLabelableReason> reason;  // why not labelable (nullopt when labelable): what tables count
  std::string reason_detail;                 // the same for people, with ids and times (empty when labelable)
  std::vector<LabeledStep> steps;            // one per sample; empty when the samples could not be smoothed
  std::vector<data::Action> ordered;         // ordered sequence (c, ll, c), empty when not labelable
  std::vector<LaneChange> lane_changes;
  std::size_t hmm_states = 0;      // candidate lanes summed over the steps (HMM size)
  std::size_t max_hmm_states = 0;  // largest candidate set of one step
};

// Never throws on bad samples: too few samples (< track.min_samples), too short (< track.min_duration_s),
// non-finite values or non-increasing timestamps, off the map, an unconnected or u-turn path all give
// labelable = false and a reason. `params` must be valid (validate()). The HMM's emission and transition models
// are the paper's (LateralHeadingEmission and GraphTransitionModel of params.lanes) unless given.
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
