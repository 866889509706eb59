// Writers of the labeler's outputs: per-step labels CSV and a per-track summary in JSON Lines.
#pragma once

#include <filesystem>
#include <span>
#include <string>

#include "actseq/labeler/labeler.hpp"

namespace actseq::labeler {

// Header TRACK_ID,TIMESTAMP,X,Y,VX,VY,LANE_ID,ACTION,CONFIDENCE; one row per step of every track, in order.
// X..VY are the smoothed state (m, m/s, 3 decimals), LANE_ID the lane's external id (empty without a lane),
// ACTION a code c/tl/tr/ll/lr (empty on an unlabelable track), TIMESTAMP as read (shortest exact form).
std::string format_labels_csv(const map::LaneGraph& graph, std::span<const TrackLabels> labels);
void write_labels_csv(const map::LaneGraph& graph, std::span<const TrackLabels> labels,
                      const std::filesystem::path& path);

// One JSON object per line and track:
// {"track_id":"..","labelable":true,"reason":null,"ordered":["c","ll","c"],"steps":50}
std::string format_summary_jsonl(std::span<const TrackLabels> labels);
void write_summary_jsonl(std::span<const TrackLabels> labels, const std::filesystem::path& path);

}  // namespace actseq::labeler
