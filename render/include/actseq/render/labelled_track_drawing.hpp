// Picture of one labelled track: lanes, raw samples, the smoothed track coloured by action, the assigned lanes.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/track.hpp"
#include "actseq/map/geometry.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::render {

// One step of a labelled track as a labeler gives it: smoothed state, action and assigned lane.
struct LabelledStep {
  geometry::Point position;
  geometry::Point velocity;            // m/s; the arrow at the end points along it
  std::optional<data::Action> action;  // nullopt: no label (drawn grey)
  std::optional<map::LaneIndex> lane;  // highlighted underneath the track
};

struct LabelledTrack {
  std::vector<LabelledStep> steps;               // one per raw sample (may be empty)
  std::vector<data::Action> ordered;             // the ordered sequence, in the title when labelable
  std::optional<std::string> not_labelable_why;  // set when not labelable: printed at the bottom left
};

// One PNG of `labels` over `raw` (the samples the labeler saw) on `graph`, about 1000 px, written atomically.
void save_labelled_track_png(const map::LaneGraph& graph, const data::Track& raw, const LabelledTrack& labels,
                             const std::filesystem::path& png);

}  // namespace actseq::render
