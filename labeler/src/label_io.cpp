#include "actseq/labeler/label_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"

namespace actseq::labeler {

namespace {

// Fixed point with 3 decimals, as fmt's {:.3f} but several times faster (the hot part of writing labels): the
// value rounded to thousandths (half away from zero), printed as an integer with a point; -0.000 prints 0.000.
void append_fixed3(fmt::memory_buffer& out, double value) {
  if (!std::isfinite(value) || std::abs(value) > 1e15) {
    fmt::format_to(std::back_inserter(out), "{:.3f}", value);
    return;
  }
  long long thousandths = std::llround(value * 1000.0);
  if (thousandths < 0) {
    out.push_back('-');
    thousandths = -thousandths;
  }
  const fmt::format_int whole(thousandths / 1000);
  out.append(whole.data(), whole.data() + whole.size());
  const auto fraction = static_cast<int>(thousandths % 1000);
  const char digits[4] = {'.', static_cast<char>('0' + fraction / 100), static_cast<char>('0' + fraction / 10 % 10),
                          static_cast<char>('0' + fraction % 10)};
  out.append(digits, digits + 4);
}

void append(fmt::memory_buffer& out, std::string_view text) { out.append(text.data(), text.data() + text.size()); }

}  // namespace

void append_labels_csv_rows(const map::LaneGraph& graph, const TrackLabels& track, std::string& out) {
  fmt::memory_buffer rows;
  rows.reserve(track.steps.size() * 96);
  for (const LabeledStep& step : track.steps) {
    const KinematicState& s = step.state;
    for (double v : {s.t_s, s.position.x(), s.position.y(), s.velocity.x(), s.velocity.y(), step.confidence})
      if (!std::isfinite(v))
        throw GeometryError(fmt::format("track {}: the labeler produced a non-finite value at t={} (not written)",
                                        track.track_id, s.t_s));
    append(rows, track.track_id);
    rows.push_back(',');
    fmt::format_to(std::back_inserter(rows), "{}", s.t_s);  // shortest form that reads back exactly
    for (double v : {s.position.x(), s.position.y(), s.velocity.x(), s.velocity.y()}) {
      rows.push_back(',');
      append_fixed3(rows, v);
    }
    rows.push_back(',');
    if (step.lane) append(rows, graph.lane(*step.lane).external_id);
    rows.push_back(',');
    if (step.action) append(rows, data::to_code(*step.action));
    rows.push_back(',');
    append_fixed3(rows, step.confidence);
    rows.push_back('\n');
  }
  out.append(rows.data(), rows.size());
}

std::string format_labels_csv(const map::LaneGraph& graph, std::span<const TrackLabels> labels) {
  std::string out(labels_csv_header);
  std::size_t rows = 0;
  for (const auto& track : labels) rows += track.steps.size();
  out.reserve(out.size() + rows * 96);
  for (const auto& track : labels) append_labels_csv_rows(graph, track, out);
  return out;
}

void write_labels_csv(const map::LaneGraph& graph, std::span<const TrackLabels> labels,
                      const std::filesystem::path& path) {
  write_file_atomically(path, format_labels_csv(graph, labels));
}

std::string summary_jsonl_line(const TrackLabels& track) {
  nlohmann::json ordered = nlohmann::json::array();
  for (data::Action a : track.ordered) ordered.push_back(std::string(data::to_code(a)));
  nlohmann::json line = {{"track_id", track.track_id},
                         {"labelable", track.labelable},
                         {"reason", track.labelable ? nlohmann::json(nullptr) : nlohmann::json(track.reason_detail)},
                         {"ordered", ordered},
                         {"steps", track.steps.size()}};
  if (track.map_cut) {  // only on a cut track: the lines of every other track keep their bytes
    const MapCut& cut = *track.map_cut;
    line["map_cut"] = {{"first_step", cut.first_step},
                       {"end_step", cut.end_step},
                       {"cut_at_start", cut.cut_at_start},
                       {"cut_at_end", cut.cut_at_end},
                       {"detail", cut.detail}};
  }
  return line.dump() + '\n';
}

std::string format_summary_jsonl(std::span<const TrackLabels> labels) {
  std::string out;
  for (const auto& track : labels) out += summary_jsonl_line(track);
  return out;
}

void write_summary_jsonl(std::span<const TrackLabels> labels, const std::filesystem::path& path) {
  write_file_atomically(path, format_summary_jsonl(labels));
}

}  // namespace actseq::labeler
