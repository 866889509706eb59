// `actseq sim check-labeler` as a function: simulations, the check, and the report files it leaves in OUT.
#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/eval/report.hpp"
#include "actseq/pipeline/label_plots.hpp"
#include "actseq/render/metric_charts.hpp"
#include "actseq/studies/labeler_check.hpp"

namespace actseq::studies {

namespace {

namespace fs = std::filesystem;

std::string sequence_slug(const std::vector<data::Action>& sequence) {
  std::string out;
  for (auto a : sequence) {
    if (!out.empty()) out += '-';
    out += data::to_code(a);
  }
  return out.empty() ? "none" : out;
}

// report.md is the summary plus links to the confusion matrices; each level's CSV, PNG and failure pictures.
void write_report_files(const LabelerCheckReport& report, const LabelerCheckOptions& options,
                        const std::vector<sim::TruthRun>& runs, const fs::path& out) {
  write_file_atomically(out / "report.json", to_json(report, options).dump(2) + "\n");
  std::string md = to_markdown(report, options);
  md += "\nConfusion matrices (5 s windows, rows = truth): ";
  for (const auto& level : report.levels) {
    const std::string tag = fmt::format("noise_{:.1f}", level.sigma_m);
    const eval::ConfusionMatrix& confusion = level.window_steps.confusion;
    eval::write_confusion_csv(confusion, out / fmt::format("confusion_{}.csv", tag));
    render::save_action_confusion_png(
        {fmt::format("{}: labeler vs truth, noise {:.1f} m", report.scenario, level.sigma_m), confusion.counts(),
         confusion.row_normalised()},
        out / fmt::format("confusion_{}.png", tag));
    md += fmt::format("[{0}](confusion_{0}.png) ", tag);
    std::size_t n = 0;
    for (const auto& f : level.failures) {
      const fs::path png = out / "failures" / tag /
                           fmt::format("{:02}_{}_{}_{}_truth_{}_label_{}.png", n++, f.kind, f.run, f.window.id,
                                       sequence_slug(data::ordered_sequence(f.truth)), sequence_slug(f.labels.ordered));
      const auto run = std::find_if(runs.begin(), runs.end(), [&](const auto& r) { return r.dir.filename() == f.run; });
      if (run == runs.end())
        throw InternalError(fmt::format("failure example names run {}, which was not checked", f.run));
      pipeline::plot_track_labels(run->graph, f.window, f.labels, png);
    }
  }
  md += "\n\nPictures of failing windows: `failures/noise_*/` (file names give truth and labeler sequences).\n";
  write_file_atomically(out / "report.md", md);
}

}  // namespace

void LabelerCheckStudy::validate() const {
  simulation.validate();
  check.validate();
  if (out.empty()) throw ConfigError("check-labeler: no output folder given");
}

LabelerCheckReport run_labeler_check_study(const LabelerCheckStudy& study, const CheckProgress& progress) {
  study.validate();
  const auto say = [&](const std::string& message) {
    if (progress) progress(message);
  };
  say(fmt::format("simulating {} seed(s) of {} ({} at a time)", study.simulation.seeds.size(),
                  study.simulation.scenario.string(), study.simulation.jobs));
  const std::vector<fs::path> dirs = sim::run_batch(study.simulation, study.out / "runs");
  std::vector<sim::TruthRun> runs;
  runs.reserve(dirs.size());
  for (const auto& d : dirs) runs.push_back(sim::read_truth_run(d));
  say("labeling tracks and 5 s windows");
  LabelerCheckReport report = check_labeler(runs, study.check, progress);
  write_report_files(report, study.check, runs, study.out);
  return report;
}

}  // namespace actseq::studies
