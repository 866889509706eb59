// The online half of a replay, behind plain interfaces (no libsumo, no LibTorch here): the recording as it grows,
// the samples of the vehicles around the ego made from it exactly as the SUMO dataset makes them, the network
// called on them in batches, and the loop that steps any sim::Simulator (a FakeSimulator in tests).
//
// Causality by construction: a prediction at time t reads the live recording, which holds samples up to t only
// (the recorder sees one simulation step at a time), and the sample takes the target's and its neighbours'
// samples at or before t0 <= t (WindowSampler::observed_content). The truth is recorded beside it and read only
// after the run, for scoring.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "actseq/data/signals.hpp"
#include "actseq/data/track.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/pipeline/dataset_build.hpp"
#include "actseq/predictor/baselines.hpp"
#include "actseq/predictor/batch_predictor.hpp"
#include "actseq/predictor/raster.hpp"
#include "actseq/replay/replay.hpp"
#include "actseq/sim/ground_truth.hpp"
#include "actseq/sim/noise.hpp"
#include "actseq/sim/simulator.hpp"

namespace actseq::replay {

// The network as the replay calls it (predictor::Network loads a model folder into one; tests may use their own).
using BatchPredictor = predictor::BatchPredictor;

// The recording so far: one track per vehicle, in order of first recorded sample, samples appended in time order.
class LiveRecording {
 public:
  explicit LiveRecording(std::string city);
  void add(const std::string& vehicle_id, const data::TrackSample& sample);
  const data::Scene& scene() const { return scene_; }
  std::optional<std::size_t> find(const std::string& vehicle_id) const;
  data::Scene release() && { return std::move(scene_); }

 private:
  data::Scene scene_;
  std::unordered_map<std::string, std::size_t> index_;
};

struct OnlinePredictorParams {
  pipeline::SampleParams sample;  // window, smoother, neighbour radius: the SUMO dataset build's defaults
  std::size_t batch_size = 64;
  void validate() const;  // ConfigError
};

// Why a vehicle in range got no prediction at a round.
struct OnlineSkips {
  std::size_t short_history = 0;  // less than the window's 2 s observed (1.9 s span) recorded so far
  std::size_t gap = 0;            // a gap over max_gap_s in the last 2 s, or no sample in the last max_gap_s
  void merge(const OnlineSkips& other) {
    short_history += other.short_history;
    gap += other.gap;
  }
};

// The network's input for track `target` of the sampler's scene at `now_s`, or nullopt (counted in `skips`) when its
// recording is too short or has a gap: t0 = the target's latest sample (at most spec.max_gap_s before now), then
// WindowSampler::observed_content(target, t0) and data::assemble_inputs. For a window the dataset build samples, the
// agents, origin and target equal those of WindowSampler::assemble's sample (no future, no labels here).
std::optional<data::Sample> online_sample(const pipeline::WindowSampler& sampler, const data::Scene& scene,
                                          std::size_t target, double now_s, const data::WindowSpec& spec,
                                          OnlineSkips& skips);

// One prediction round's samples: what the dataset build's WindowSampler makes of a window, from the live recording.
class OnlinePredictor {
 public:
  // Keeps references to `graph` and `model`.
  OnlinePredictor(const map::LaneGraph& graph, BatchPredictor& model, OnlinePredictorParams params);
  // A predictor of samples instead of rasters (the map heuristic, k-NN, always cruise: replay_predictors.hpp), called
  // on the same samples; its steps must be the replay's 30. Keeps references to `graph` and `model`.
  OnlinePredictor(const map::LaneGraph& graph, const predictor::SamplePredictor& model, OnlinePredictorParams params);

  struct Round {
    std::vector<OnlinePrediction> predictions;  // in the order of `targets` (skipped ones left out)
    OnlineSkips skips;
    double sample_s = 0;   // wall time building and rasterizing the samples
    double network_s = 0;  // wall time in the network
  };
  // Predicts the tracks `targets` (indices into recording.tracks) at `now_s`: t0 = the target's latest sample (at most
  // max_gap_s before now), its sample from the recording's samples at or before t0 only. `signals`: the traffic-light
  // states recorded so far (a SignalRecorder's record, steps up to now), drawn as a dataset sample of the same t0
  // draws them (predictor::sample_signals); null or without rows: the layer stays zeros, as on a net without lights.
  Round predict(const data::Scene& recording, std::span<const std::size_t> targets, double now_s,
                const data::SignalRecord* signals = nullptr);
  // True when the network draws the traffic-light layer: only then does run_replay_loop record the live signal
  // states (the paper's and other configs pay nothing).
  bool draws_traffic_lights() const;

 private:
  // Writes the probabilities of `samples` into `out` (n x 30 x 5): rasters through the network, or the samples
  // through the sample predictor. Returns the wall time of the model's call (the network's, or the whole rule's).
  double predict_batch(std::span<const data::Sample> samples, std::vector<float>& out);
  // signals_ resolved in graph_ from `record` when it has rows it did not have yet (the record only grows).
  void update_signals(const data::SignalRecord* record);

  const map::LaneGraph& graph_;
  BatchPredictor* network_ = nullptr;                         // one of the two
  const predictor::SamplePredictor* sample_model_ = nullptr;  // is set
  OnlinePredictorParams params_;
  std::optional<predictor::Rasterizer> rasterizer_;  // the network's
  std::vector<float> rasters_;
  std::optional<predictor::MapSignals> signals_;  // the live record's lanes in graph_; empty: no state known
  std::size_t signal_rows_ = 0;                   // rows of the record signals_ was resolved from
  std::vector<predictor::LaneSignal> sample_signals_;
};

// One vehicle at one video frame (the truth pose: the video shows where vehicles are).
struct VehicleSnapshot {
  std::string id;
  geometry::Point centre_m = geometry::Point::Zero();
  double heading_rad = 0;
  double length_m = 5.0;
};
struct FrameSnapshot {
  double time_s = 0;
  std::string ego_id;  // empty: no ego at this frame
  std::vector<VehicleSnapshot> vehicles;
};

struct ReplayLoopParams {
  EgoSelection ego;
  AutoEgoRule auto_ego;
  double radius_m = 50.0;
  double every_s = 0.5;
  double duration_s = 60.0;
  double step_s = 0.1;
  sim::NoiseParams noise;  // the recording model (noise.driver: the scenario's driver behaviour)
  std::uint64_t noise_seed = 1;
  std::string city;            // the recording's city (the scenario's name)
  double frame_every_s = 0.1;  // snapshots for the video; 0: none
  void validate() const;       // ConfigError
};

// One prediction round's cost: the wall time of the loop since the previous round (its simulation steps, the
// recording and this round's prediction), so the real-time factor of rounds with many vehicles can be told apart.
struct RoundTiming {
  double time_s = 0;
  std::size_t predictions = 0;
  double loop_wall_s = 0;
  double prediction_wall_s = 0;
};

// An ego's time as the ego (auto picks a new one when its ego leaves the road).
struct EgoSpan {
  std::string id;
  double from_s = 0;
  double to_s = 0;
};

struct ReplayRecord {
  sim::GroundTruth truth;
  data::Scene recording;                      // the online recording of the whole run
  std::vector<OnlinePrediction> predictions;  // round after round; within a round by recording order
  std::vector<double> prediction_round_s;     // parallel to predictions: the time of the round that made each
  std::vector<EgoSpan> egos;
  std::vector<FrameSnapshot> frames;
  std::vector<RoundTiming> round_timings;
  std::size_t rounds = 0;
  OnlineSkips skips;
  std::size_t recorded_samples = 0;
  std::size_t dropped_samples = 0;
  double simulated_s = 0;
  double wall_s = 0;        // the whole loop
  double prediction_s = 0;  // of which samples + network
  double network_s = 0;     // of which the network
  std::size_t teleports = 0;
  data::SignalRecord signals;  // the live traffic-light states, recorded only when the network draws them
};

// Steps an already started simulator to params.duration_s, recording truth and the online recording each step,
// predicting every params.every_s, calling `on_step` after each step while there is an ego. `progress` about once per
// simulated second.
ReplayRecord run_replay_loop(sim::Simulator& simulator, const map::LaneGraph& graph, const ReplayLoopParams& params,
                             OnlinePredictor& predictor, const StepHook& on_step = {},
                             const std::function<void(const ReplayProgress&)>& progress = {});

}  // namespace actseq::replay
