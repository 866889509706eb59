// Scores of a replay's online predictions after the run, against the SUMO truth and against the labeler's labels of
// the whole online recording (bidirectional, every track labeled once as `actseq label` does): AP and mAP over
// (prediction, step) pairs and top-1/2/3 ordered sequences (eval's functions, as `actseq eval`), the same by lead
// time, and how early each true lane change or turn was anticipated.
//
// A prediction whose 3 s future runs past the end of its vehicle's truth (the run ended, the vehicle left the
// network or the recording) is scored on the steps that exist for AP (the missing steps are counted), and left out
// of the top-N scores, which need all 30 steps.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/eval/prediction_metrics.hpp"
#include "actseq/labeler/params.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/replay/open_loop.hpp"
#include "actseq/replay/replay_online.hpp"

namespace actseq::replay {

// Future steps by how far ahead they are: 0-1 s (steps 1-10), 1-2 s (11-20), 2-3 s (21-30).
struct LeadBand {
  const char* name;
  std::size_t first_step;  // 1-based future step
  std::size_t last_step;
};
inline constexpr std::array<LeadBand, 3> kLeadBands = {{{"0-1 s", 1, 10}, {"1-2 s", 11, 20}, {"2-3 s", 21, 30}}};

struct ReplayTruthScores {
  std::size_t predictions = 0;    // with at least one scored step
  std::size_t without_truth = 0;  // a vehicle without truth (SUMO: not labelable, u-turn, teleport...; labeler: ditto)
  std::size_t past_end = 0;       // a vehicle with truth, but none of the 30 future steps within it (the run ended)
  std::size_t missing_steps = 0;  // steps of scored predictions past the end of the truth: not scored
  std::size_t full_future = 0;    // all 30 steps: the top-N set
  eval::StepMetrics steps;
  std::array<eval::StepMetrics, kLeadBands.size()> by_lead;
  eval::SequenceMetrics sequences;
};

// One true maneuver (a run of one non-cruise action in the SUMO truth) and how early it was predicted.
struct ManeuverEvent {
  std::string vehicle_id;
  data::Action action = data::Action::cruise;
  double start_s = 0;
  bool observed = false;  // some prediction of the vehicle was made in the 3 s before the start
  // start_s - the first t0 in [start - 3 s, start) whose prediction gave the action p >= threshold at some step.
  std::optional<double> anticipation_s;
};

struct AnticipationSummary {
  std::size_t events = 0;
  std::size_t observed = 0;     // predicted at least once in the 3 s before
  std::size_t anticipated = 0;  // of the observed: p >= threshold before the start
  std::optional<double> median_s;
  std::size_t never() const { return observed - anticipated; }
};

struct ReplayScores {
  ReplayTruthScores sumo;
  ReplayTruthScores labeler;
  std::size_t recording_tracks = 0;
  std::size_t labelable_tracks = 0;  // by the labeler
  double threshold = 0.5;
  std::vector<ManeuverEvent> maneuvers;  // in truth order
  AnticipationSummary lane_changes;
  AnticipationSummary turns;
  OpenLoopScores open_loop;  // filled by run_replay (score_open_loop), with the replay's period and hysteresis
};

// `threads`: the labeler's (0: all cores).
ReplayScores score_replay(const ReplayRecord& record, const map::LaneGraph& graph,
                          const labeler::LabelerParams& labeler_params, unsigned threads, double threshold = 0.5);

}  // namespace actseq::replay
