#include "actseq/studies/build_report_sumo.hpp"

#include "actseq/core/folder_lock.hpp"

namespace actseq::studies {

SumoBuildSession run_sumo_build(const SumoBuildOptions& options, const pipeline::BuildProgressCallback& progress) {
  const pipeline::LoadAverage load_at_start = pipeline::load_average();
  options.validate();  // before the folder is made or locked
  // Held through the report and the stats: a second build never sees them half written.
  const FolderLock lock(options.out);
  SumoBuildSession session;
  session.build = build_sumo_dataset_in_locked_folder(options, progress);
  const SumoBuildReport& report = session.build;
  if (!report.already_built)
    pipeline::write_build_report(options.out,
                                 {{"source", "sumo"},
                                  {"runs", report.units},
                                  {"runs_labeled", report.runs_labeled},
                                  {"runs_staged_beyond", report.runs_beyond},
                                  {"samples_written", report.samples_written},
                                  {"jobs", options.jobs},
                                  {"threads", options.threads},
                                  {"seconds", report.seconds},
                                  {"simulate_seconds", report.simulate_seconds},
                                  {"label_seconds", report.label_seconds}},
                                 load_at_start);
  session.stats = pipeline::write_dataset_stats(options.out);
  return session;
}

}  // namespace actseq::studies
