#include "actseq/pipeline/label_recording.hpp"

#include <fmt/format.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <exception>
#include <fstream>
#include <optional>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/core/staged_outputs.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/labeler/label_io.hpp"
#include "actseq/map/readers.hpp"

namespace actseq::pipeline {

namespace fs = std::filesystem;

namespace {

// What one track leaves behind once its labels are formatted: the labels themselves are dropped.
struct LabelledPiece {
  std::size_t index = 0;
  std::string rows;          // its rows of the labels CSV
  std::string summary_line;  // its line of the summary (empty without --summary)
  bool labelable = false;
  std::size_t steps = 0;
  std::string track_id, reason;
  std::optional<std::string> map_cut;  // the cut's detail on a track whose off-map start or end was cut
  std::exception_ptr error;            // rethrown in file order, so the error does not depend on the threads
};

// Reads the map and the tracks side by side (each is one thread's work); a map error wins, as if read first.
std::pair<map::LoadedMap, data::Scene> read_inputs(const LabelRecordingOptions& options) {
  std::optional<map::LoadedMap> loaded;
  std::optional<data::Scene> scene;
  std::exception_ptr map_error, tracks_error;
  tbb::parallel_invoke(
      [&] {
        try {
          loaded.emplace(map::read_map(options.map_path));
        } catch (...) {
          map_error = std::current_exception();
        }
      },
      [&] {
        try {
          scene.emplace(data::read_argoverse_csv(options.tracks_path));
        } catch (...) {
          tracks_error = std::current_exception();
        }
      });
  if (map_error) std::rethrow_exception(map_error);
  if (tracks_error) std::rethrow_exception(tracks_error);
  return {std::move(*loaded), std::move(*scene)};
}

LabelRecordingReport label_and_write(const LabelRecordingOptions& options, const map::LaneGraph& graph,
                                     data::Scene& scene, StagedOutputs& outputs, std::size_t max_live_pieces) {
  const std::vector<std::size_t> selected = labeler::select_tracks(scene, options.params, options.agents);
  const fs::path labels_file = outputs.file(options.labels_path);
  errno = 0;
  std::ofstream labels(labels_file, std::ios::binary);
  if (!labels)  // the staged file's folder has the user's file system: its reason is the user's
    throw IoError(
        fmt::format("cannot write {}: {}", options.labels_path.string(), write_failure_reason(labels_file, errno)));
  labels << labeler::labels_csv_header;
  const fs::path plot_dir = options.plot_dir.empty() ? fs::path() : outputs.folder(options.plot_dir);
  std::string summary;
  LabelRecordingReport report;

  // Errors are carried to the in-order writer instead of thrown inside the pipeline: a cancelled TBB pipeline
  // destroys no piece still in flight (LeakSanitizer), and the writer sees the first failing track in file order.
  std::size_t next = 0;
  std::atomic<bool> failed = false;
  std::exception_ptr first_error;
  tbb::parallel_pipeline(
      max_live_pieces,
      tbb::make_filter<void,
                       std::size_t>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& control) -> std::size_t {
        if (next == selected.size() || failed.load()) control.stop();
        return next++;
      }) & tbb::make_filter<std::size_t, LabelledPiece>(tbb::filter_mode::parallel, [&](std::size_t index) {
        LabelledPiece piece;
        piece.index = index;
        if (failed.load()) return piece;  // written by nobody: the build has already failed
        try {
          data::Track& track = scene.tracks[selected[index]];
          const labeler::TrackLabels labels = labeler::label_track(graph, track, options.params);
          labeler::append_labels_csv_rows(graph, labels, piece.rows);
          if (!options.summary_path.empty()) piece.summary_line = labeler::summary_jsonl_line(labels);
          if (!plot_dir.empty())
            options.plot_track(graph, track, labels, plot_dir / plot_file_name(index, labels.track_id));
          piece.labelable = labels.labelable;
          piece.steps = labels.steps.size();
          piece.track_id = labels.track_id;
          piece.reason = labels.reason_detail;
          if (labels.map_cut) piece.map_cut = labels.map_cut->detail;
          track.samples = {};  // each selected track is labelled once: its samples are not needed again
        } catch (...) {
          piece.error = std::current_exception();
        }
        return piece;
      }) & tbb::make_filter<LabelledPiece, void>(tbb::filter_mode::serial_in_order, [&](LabelledPiece piece) {
        if (first_error) return;
        if (piece.error) {
          first_error = piece.error;
          failed = true;
          return;
        }
        labels.write(piece.rows.data(), static_cast<std::streamsize>(piece.rows.size()));
        summary += piece.summary_line;
        ++report.tracks;
        report.labelable += piece.labelable;
        report.steps += piece.steps;
        if (!plot_dir.empty()) ++report.plots;
        if (piece.map_cut) report.map_cut.push_back({piece.track_id, std::move(*piece.map_cut)});
        if (!piece.labelable) report.not_labelable.push_back({std::move(piece.track_id), std::move(piece.reason)});
      }));
  if (first_error) std::rethrow_exception(first_error);

  errno = 0;
  labels.close();
  if (!labels)
    throw IoError(
        fmt::format("cannot write {}: {}", options.labels_path.string(), write_failure_reason(labels_file, errno)));
  if (!options.summary_path.empty()) {
    const fs::path summary_file = outputs.file(options.summary_path);
    errno = 0;
    std::ofstream out(summary_file, std::ios::binary);
    out << summary;
    out.close();
    if (!out)
      throw IoError(
          fmt::format("cannot write {}: {}", options.summary_path.string(), write_failure_reason(summary_file, errno)));
  }
  return report;
}

}  // namespace

void LabelRecordingOptions::validate() const {
  const auto require = [](const fs::path& path, const char* what) {
    if (path.empty()) throw ConfigError(fmt::format("label: {} is required", what));
  };
  require(map_path, "a map");
  require(tracks_path, "a tracks CSV");
  require(labels_path, "a labels output file");
  if (!plot_dir.empty() && !plot_track) throw ConfigError("label: a plot folder needs a plot function");
  validate_thread_count(threads, "label threads");  // 65537 threads crashed inside TBB
  params.validate();
}

std::string plot_file_name(std::size_t index, const std::string& track_id) {
  std::string safe = track_id;
  for (char& ch : safe)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.')) ch = '_';
  return fmt::format("{:04d}_{}.png", index, safe.empty() ? "track" : safe);
}

LabelRecordingReport label_recording(const LabelRecordingOptions& options) {
  options.validate();
  const auto run = [&] {
    auto [loaded, scene] = read_inputs(options);
    StagedOutputs outputs;
    // A few pieces per thread keep every thread busy while a long track holds up the in-order writer.
    const auto max_live_pieces = 4 * static_cast<std::size_t>(tbb::this_task_arena::max_concurrency());
    LabelRecordingReport report = label_and_write(options, loaded.graph, scene, outputs, max_live_pieces);
    outputs.commit();
    return report;
  };
  if (options.threads == 0) return run();
  tbb::task_arena arena(static_cast<int>(options.threads));
  return arena.execute(run);
}

}  // namespace actseq::pipeline
