#include "actseq/labeler/label_io.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"

namespace actseq::labeler {

std::string format_labels_csv(const map::LaneGraph& graph, std::span<const TrackLabels> labels) {
  std::string out = "TRACK_ID,TIMESTAMP,X,Y,VX,VY,LANE_ID,ACTION,CONFIDENCE\n";
  std::size_t rows = 0;
  for (const auto& track : labels) rows += track.steps.size();
  out.reserve(out.size() + rows * 96);
  auto sink = std::back_inserter(out);
  for (const auto& track : labels) {
    for (const LabeledStep& step : track.steps) {
      const KinematicState& s = step.state;
      fmt::format_to(sink, "{},{},{:.3f},{:.3f},{:.3f},{:.3f},{},{},{:.3f}\n", track.track_id, s.t_s, s.position.x(),
                     s.position.y(), s.velocity.x(), s.velocity.y(),
                     step.lane ? std::string_view(graph.lane(*step.lane).external_id) : std::string_view(),
                     step.action ? data::to_code(*step.action) : std::string_view(), step.confidence);
    }
  }
  return out;
}

void write_labels_csv(const map::LaneGraph& graph, std::span<const TrackLabels> labels,
                      const std::filesystem::path& path) {
  write_file_atomically(path, format_labels_csv(graph, labels));
}

std::string format_summary_jsonl(std::span<const TrackLabels> labels) {
  std::string out;
  for (const auto& track : labels) {
    nlohmann::json ordered = nlohmann::json::array();
    for (data::Action a : track.ordered) ordered.push_back(std::string(data::to_code(a)));
    nlohmann::json line = {{"track_id", track.track_id},
                           {"labelable", track.labelable},
                           {"reason", track.labelable ? nlohmann::json(nullptr) : nlohmann::json(track.reason)},
                           {"ordered", ordered},
                           {"steps", track.steps.size()}};
    out += line.dump();
    out += '\n';
  }
  return out;
}

void write_summary_jsonl(std::span<const TrackLabels> labels, const std::filesystem::path& path) {
  write_file_atomically(path, format_summary_jsonl(labels));
}

}  // namespace actseq::labeler
