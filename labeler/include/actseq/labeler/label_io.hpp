// Writers of the labeler's outputs: per-step labels CSV and a per-track summary in JSON Lines.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "actseq/labeler/labeler.hpp"

namespace actseq::labeler {

// Header TRACK_ID,TIMESTAMP,X,Y,VX,VY,LANE_ID,ACTION,CONFIDENCE; one row per step of every track, in order.
// X..VY are the smoothed state (m, m/s, 3 decimals), LANE_ID the lane's external id (empty without a lane),
// ACTION a code c/tl/tr/ll/lr (empty on an unlabelable track, and on the steps a map cut left out: LANE_ID is empty
// there too), TIMESTAMP as read (shortest exact form).
// GeometryError instead of writing a non-finite number. The rows of one track, without the header, are
// append_labels_csv_rows's (a big recording is written track by track).
inline constexpr std::string_view labels_csv_header = "TRACK_ID,TIMESTAMP,X,Y,VX,VY,LANE_ID,ACTION,CONFIDENCE\n";
std::string format_labels_csv(const map::LaneGraph& graph, std::span<const TrackLabels> labels);
void append_labels_csv_rows(const map::LaneGraph& graph, const TrackLabels& track, std::string& out);
void write_labels_csv(const map::LaneGraph& graph, std::span<const TrackLabels> labels,
                      const std::filesystem::path& path);

// One JSON object per line and track:
// {"track_id":"..","labelable":true,"reason":null,"ordered":["c","ll","c"],"steps":50}
// plus, on a track whose off-map start or end was cut (TrackLabels::map_cut), "map_cut":{"first_step",
// "end_step","cut_at_start","cut_at_end","detail"}; "ordered" is then the labelled part's.
// The file is the tracks' summary_jsonl_line (each ends in '\n') one after the other.
std::string format_summary_jsonl(std::span<const TrackLabels> labels);
std::string summary_jsonl_line(const TrackLabels& track);
void write_summary_jsonl(std::span<const TrackLabels> labels, const std::filesystem::path& path);

}  // namespace actseq::labeler
