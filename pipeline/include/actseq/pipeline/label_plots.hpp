// Pictures of the labeler's output: one PNG per labelled track (lanes, raw and smoothed track, actions, lanes).
#pragma once

#include <filesystem>
#include <span>

#include "actseq/data/track.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::pipeline {

// One PNG of `labels` (the labeler's output for `raw`), written atomically to `png`.
void plot_track_labels(const map::LaneGraph& graph, const data::Track& raw, const labeler::TrackLabels& labels,
                       const std::filesystem::path& png);

// One PNG per track into `dir` (created), named <index>_<track id with unsafe characters as _>.png.
// Returns how many were written.
std::size_t plot_scene_labels(const map::LaneGraph& graph, const data::Scene& scene,
                              std::span<const labeler::TrackLabels> labels, const std::filesystem::path& dir);

}  // namespace actseq::pipeline
