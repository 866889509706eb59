// The files a replay writes besides its video: predictions.csv, metrics.json and report.md.
#pragma once

#include <filesystem>
#include <string>

#include "actseq/replay/replay.hpp"
#include "actseq/replay/replay_online.hpp"
#include "actseq/replay/replay_scoring.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/sim/scenario_build.hpp"

namespace actseq::replay {

// What the files say about how the replay was made (copies of run_replay's configs, not references to them).
struct ReplayReportInputs {
  ReplayOptions options;
  sim::Scenario scenario;
  sim::RunDraws draws;
  std::string engine;      // "SUMO 1.15.0"
  std::string model_name;  // the model's config name
  ReplayLoopParams loop;
};

// VEHICLE,MADE_AT,ROUND,SEQUENCE,c1,tl1,tr1,ll1,lr1,c2,...,lr30: one row per prediction, its most likely ordered
// sequence ("c;ll") and its 30 x 5 probabilities to 3 decimals.
void write_replay_predictions_csv(const ReplayRecord& record, const std::filesystem::path& path);
void write_replay_metrics(const ReplayRecord& record, const ReplayScores& scores, const ReplaySummary& summary,
                          const ReplayReportInputs& inputs, const std::filesystem::path& path);
// open_loop.png: per class, the median lead time against false alarms per vehicle-hour over the threshold sweep,
// and the share of events detected against the same.
void write_open_loop_figure(const OpenLoopScores& scores, const std::filesystem::path& path);
void write_replay_report(const ReplayRecord& record, const ReplayScores& scores, const ReplaySummary& summary,
                         const ReplayReportInputs& inputs, const std::filesystem::path& path);

}  // namespace actseq::replay
