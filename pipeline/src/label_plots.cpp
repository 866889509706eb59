#include "actseq/pipeline/label_plots.hpp"

#include <fmt/format.h>

#include <cctype>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/render/labelled_track_drawing.hpp"

namespace actseq::pipeline {

namespace {

std::string safe_file_name(const std::string& id) {
  std::string out = id;
  for (char& ch : out)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.')) ch = '_';
  return out.empty() ? "track" : out;
}

render::LabelledTrack labelled_track(const labeler::TrackLabels& labels) {
  render::LabelledTrack out;
  out.steps.reserve(labels.steps.size());
  for (const auto& step : labels.steps)
    out.steps.push_back({step.state.position, step.state.velocity, step.action, step.lane});
  out.ordered = labels.ordered;
  if (!labels.labelable) out.not_labelable_why = labels.reason_detail;
  return out;
}

}  // namespace

void plot_track_labels(const map::LaneGraph& graph, const data::Track& raw, const labeler::TrackLabels& labels,
                       const std::filesystem::path& png) {
  render::save_labelled_track_png(graph, raw, labelled_track(labels), png);
}

std::size_t plot_scene_labels(const map::LaneGraph& graph, const data::Scene& scene,
                              std::span<const labeler::TrackLabels> labels, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create the plot folder: {}", dir.string(), ec.message()));
  std::size_t written = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto index = scene.find(labels[i].track_id);
    if (!index) continue;  // labels always come from the scene; nothing to draw otherwise
    plot_track_labels(graph, scene.track(*index), labels[i],
                      dir / fmt::format("{:04d}_{}.png", i, safe_file_name(labels[i].track_id)));
    ++written;
  }
  return written;
}

}  // namespace actseq::pipeline
