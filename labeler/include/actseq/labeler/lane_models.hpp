// The one place the HMM's emission and transition models are chosen: by name, from LaneAssignmentParams, so every
// caller of label_track (label, dataset build, check-labeler) runs the models its config names.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "actseq/labeler/lane_assignment.hpp"
#include "actseq/labeler/params.hpp"

namespace actseq::labeler {

struct LaneModels {
  std::unique_ptr<const EmissionModel> emission;
  std::unique_ptr<const TransitionModel> transitions;
};

// The models lanes.emission_model and lanes.transition_model name, built over `params`:
// - emission "lateral_heading" (the default): LateralHeadingEmission, Gaussian in the distance to the centerline;
//   "laplace_lateral_heading": the same with a Laplace fall-off (LateralShape::laplace);
// - transitions "graph" (the default): GraphTransitionModel, the paper's weights.
// An unknown name is a ConfigError naming the parameter, the name and the known ones.
LaneModels make_lane_models(const LaneAssignmentParams& params);

// Throws the ConfigError make_lane_models would for an unknown model name (LaneAssignmentParams::validate).
void require_known_lane_models(const LaneAssignmentParams& params);

// The names make_lane_models knows, the default first.
std::vector<std::string_view> emission_model_names();
std::vector<std::string_view> transition_model_names();

}  // namespace actseq::labeler
