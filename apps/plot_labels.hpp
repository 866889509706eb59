// Pictures of labelled tracks for `actseq label --plot`: lanes, raw and smoothed track, actions, assigned lanes.
#pragma once

#include <filesystem>
#include <span>
#include <string>

#include "actseq/data/track.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::cli {

// One PNG of `labels` (the labeller's output for `raw`), written atomically to `png`.
void plot_track_labels(const map::LaneGraph& graph, const data::Track& raw, const labeler::TrackLabels& labels,
                       const std::filesystem::path& png);

// One PNG per track into `dir` (created), named <index>_<track id with unsafe characters as _>.png.
// Returns how many were written.
std::size_t plot_scene_labels(const map::LaneGraph& graph, const data::Scene& scene,
                              std::span<const labeler::TrackLabels> labels, const std::filesystem::path& dir);

}  // namespace actseq::cli
