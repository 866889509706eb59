// `actseq label` as one call: read a lane graph and an Argoverse CSV, label its tracks, write labels and summary.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "actseq/data/track.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/labeler/params.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::pipeline {

// Draws one labelled track into a PNG file (label_plots.hpp's plot_track_labels); kept a seam so that this
// pipeline builds without the renderer.
using PlotTrack = std::function<void(const map::LaneGraph& graph, const data::Track& raw,
                                     const labeler::TrackLabels& labels, const std::filesystem::path& png)>;

struct LabelRecordingOptions {
  std::filesystem::path map_path;      // SUMO .net.xml, Argoverse 1 XML or Argoverse 2 JSON
  std::filesystem::path tracks_path;   // Argoverse 1 forecasting CSV
  std::filesystem::path labels_path;   // labels CSV (label_io.hpp's layout)
  std::filesystem::path summary_path;  // JSON Lines, one per labelled track; empty: none
  std::filesystem::path plot_dir;      // one PNG per labelled track (plot_file_name); empty: none
  PlotTrack plot_track;                // required with plot_dir
  labeler::LabelerParams params;
  labeler::AgentSelection agents = labeler::AgentSelection::focal;
  unsigned threads = 0;  // 0: all cores, at most max_thread_count; the output does not depend on it

  // ConfigError: a required path missing, plot_dir without plot_track, threads out of range, invalid params.
  void validate() const;
};

struct NotLabelableTrack {
  std::string track_id;
  std::string reason;  // TrackLabels::reason_detail
};

// A labelled track whose off-map start or end was cut (track.label_on_map_part).
struct MapCutTrack {
  std::string track_id;
  std::string detail;  // TrackLabels::map_cut's
};

struct LabelRecordingReport {
  std::size_t tracks = 0;                        // labelled (selected) tracks
  std::size_t labelable = 0;                     // of those
  std::size_t steps = 0;                         // rows of the labels CSV
  std::size_t plots = 0;                         // PNG files written
  std::vector<NotLabelableTrack> not_labelable;  // in file order
  std::vector<MapCutTrack> map_cut;              // of the labelable ones, in file order
};

// "<index, 4 digits>_<track id with characters other than [A-Za-z0-9._-] as _>.png"; index counts labelled tracks.
std::string plot_file_name(std::size_t index, const std::string& track_id);

// Reads the map and the tracks, labels the selected tracks on `threads` threads and writes the outputs, all staged
// and moved into place together at the end (a failure leaves none of them). A big recording streams: each
// track's labels are formatted as soon as they are ready, written in file order and dropped, and its samples freed,
// so memory holds the tracks once plus a few tracks' labels, not every output at once.
LabelRecordingReport label_recording(const LabelRecordingOptions& options);

}  // namespace actseq::pipeline
