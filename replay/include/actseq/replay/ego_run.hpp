// One replay's ego under one policy (issue #12, "closing the loop"): the replay's step hook that observes the ego and
// its neighbours, lets the gap-opening controller act on the ego, and records what the comparison of policies needs
// (the ego's speed and leader gap per step, every vehicle's lane changes, the controller's interventions).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "actseq/replay/ego_controller.hpp"
#include "actseq/replay/ego_interface.hpp"
#include "actseq/replay/ego_metrics.hpp"
#include "actseq/replay/oracle_degradation.hpp"
#include "actseq/sim/simulator.hpp"

namespace actseq::replay {

struct EgoRunOptions {
  EgoPolicy policy = EgoPolicy::default_driver;
  GapOpeningParams gap;
  EgoMetricsParams metrics;
  double neighbour_radius_m = 60.0;  // vehicles the controller looks at (the predictions cover the replay's radius)
  double leader_range_m = 150.0;     // how far ahead the leader is looked for
  // The oracle's truth: the lane changes of the reference pass (the default ego on the same scenario and seed),
  // read by run_replay from reference_file (lane_changes.csv; an input of the replay, so it may not lie in --out).
  std::filesystem::path reference_file;
  LaneChangeTimeline reference;
  // A degraded oracle (issue #21's arms): the reference made late, incomplete or noisy before the oracle uses it.
  OracleDegradation degradation;

  void validate() const;  // ConfigError
};

// The vehicle ahead of the ego changed to one that had just changed lanes (a lane change ending within 1 s before),
// at most GapOpeningParams::max_gap_ahead_m ahead.
struct CutIn {
  double t_s = 0;
  std::string vehicle_id;
  double gap_m = 0;  // bumper to bumper when it became the leader
};

struct Intervention {
  double start_s = 0;
  std::string cause_id;
  double cut_in_probability = 0;
  bool cause_changed_lanes = false;  // the neighbour changed lanes within the horizon after the start (in this pass)
  // A realised conflict: the neighbour cut in in front of the ego within the horizon + 2 s after the start (this
  // pass). An intervention without one is unnecessary (issue #21's count).
  bool cause_cut_in = false;
};

// Interventions whose cause did not cut in front of the ego (see Intervention::cause_cut_in).
std::size_t unnecessary_interventions(const std::vector<Intervention>& interventions);

struct EgoRunReport {
  std::string ego_id;
  EgoPolicy policy = EgoPolicy::default_driver;
  GapOpeningParams gap;
  EgoMetricsParams metric_params;
  OracleDegradation degradation;
  std::optional<double> first_seen_s;
  std::optional<double> arrived_s;
  EgoMetrics metrics;
  std::vector<EgoSample> series;
  std::vector<CutIn> cut_ins;
  std::vector<Intervention> interventions;
  std::size_t steps_intervening = 0;
  LaneChangeTimeline lane_changes;  // every vehicle's, while the ego was on the road
};

class EgoRun {
 public:
  explicit EgoRun(EgoRunOptions options);

  // The replay's StepHook (see ego_interface.hpp): called after every simulation step while there is an ego.
  void on_step(sim::Simulator& simulator, const std::string& ego_id, double time_s,
               std::span<const OnlinePrediction> neighbour_predictions);
  // A StepHook that forwards to on_step; this EgoRun must outlive the replay that calls it.
  StepHook hook();

  // `run_end_s`: when the replay stopped. The replay calls the hook only while the ego is on the road, so an ego whose
  // last step came earlier than the run's last left the network: it arrived one step after its last sample (a
  // teleport that never ends before the run does would count as an arrival; SUMO's default teleport time is 300 s).
  EgoRunReport finish(double run_end_s, double step_s = 0.1) &&;

 private:
  LaneChangeOutlook outlook_of(const std::string& vehicle_id, double time_s,
                               std::span<const OnlinePrediction> predictions) const;

  EgoRunOptions options_;
  EgoController controller_;
  CutInYield yield_;          // used with GapDecision::yield
  FalseAlarms false_alarms_;  // a degraded oracle's, added to the reference's outlook
  LaneChangeRecorder lane_changes_;
  EgoRunReport report_;
  std::optional<std::string> last_leader_;
};

// ego.json: policy, parameters, metrics, interventions, cut-ins (no series).
std::string format_ego_report_json(const EgoRunReport& report);
// Into dir (atomic files): ego.json, ego_series.csv (T_S,SPEED_MPS,LEADER_GAP_M), lane_changes.csv.
void write_ego_outputs(const EgoRunReport& report, const std::filesystem::path& dir);

}  // namespace actseq::replay
