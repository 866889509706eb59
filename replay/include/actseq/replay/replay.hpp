// `actseq replay`: a SUMO scenario stepped through the simulator adapter while the network predicts, online, the
// next 3 s of actions of the vehicles around an ego from the noisy recording so far; scored afterwards against the
// SUMO truth and the labeler's labels, and rendered.
//
// The ego's interface (OnlinePrediction, StepHook) is ego_interface.hpp; with ReplayOptions::ego_control the replay
// runs an EgoRun (ego_run.hpp) and writes its files into DIR too.
//
// Output folder DIR (staged beside it and swapped in whole, like `sim run`; never an input's folder):
//   DIR/metrics.json     scores (mAP, top-1/2/3, by lead time, anticipation of maneuvers), counts, real-time factor
//   DIR/report.md        the same for people, with the command's options
//   DIR/predictions.csv  every online prediction: vehicle, made_at, 30 x 5 probabilities
//   DIR/open_loop.png    the open-loop companions' figure (open_loop.hpp): lead time against false alarms per class
//   DIR/video.mp4 or DIR/frames/  the rendering (render/replay_video.hpp), unless video is off
//   DIR/ego.json, DIR/ego_series.csv, DIR/lane_changes.csv  the controlled ego's run (ego_run.hpp), with ego_control
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "actseq/labeler/smoother.hpp"
#include "actseq/predictor/batch_predictor.hpp"
#include "actseq/replay/ego_interface.hpp"
#include "actseq/replay/ego_run.hpp"
#include "actseq/replay/open_loop.hpp"
#include "actseq/replay/replay_predictors.hpp"
#include "actseq/sim/simulator.hpp"

namespace actseq::replay {

// Whose neighbours are predicted: a named vehicle, one chosen by `choose_auto_ego`, or every vehicle (no ego).
struct EgoSelection {
  enum class Kind { id, automatic, none };
  Kind kind = Kind::automatic;
  std::string id;  // Kind::id only

  // "auto", "none" or a vehicle id; ConfigError for an empty text.
  static EgoSelection parse(const std::string& text);
  std::string describe() const;  // "auto", "none", "id veh12"
};

// --ego auto: the first vehicle (in SUMO's order of appearance) that appears at or after `warmup_s` and is still on
// the road `min_life_s` later is the ego from then on; until then no prediction is made for lack of an ego. With
// these defaults a 60 s replay starts predicting after about 20 s.
struct AutoEgoRule {
  double warmup_s = 10.0;
  double min_life_s = 10.0;  // a vehicle the replay cannot follow for this long is a poor ego
};

struct ReplayProgress {
  double sim_time_s = 0;
  double end_s = 0;
  std::size_t predictions = 0;     // so far
  std::size_t skipped_short = 0;   // vehicles in range with less than 2 s of recording, at prediction rounds
  double real_time_factor = 0;     // simulated s per wall s so far
  std::string stage = "simulate";  // "simulate", "score", "render"
  std::size_t frames_done = 0;     // render stage
  std::size_t frames_total = 0;
};

struct ReplayOptions {
  std::filesystem::path scenario;  // scenario JSON (sim/scenario.hpp)
  std::filesystem::path model;     // model folder (predictor/model_folder.hpp), for load_model and the report
  // The predictor: the network of `model` (default), or one of replay_predictors.hpp's (then no `model`).
  PredictorChoice predictor;
  // Loads the network of `model` on `threads` threads (PredictorKind::network only): predictor::Network::load in the
  // command (replay links no LibTorch), any BatchPredictor in tests. Called once, after the options and the scenario
  // are checked and before SUMO starts; what it throws stops the run.
  std::function<std::unique_ptr<predictor::BatchPredictor>(const std::filesystem::path& model, unsigned threads)>
      load_model;
  EgoSelection ego;
  AutoEgoRule auto_ego;
  double radius_m = 50.0;  // vehicles within this distance of the ego's recorded position are predicted
  double every_s = 0.5;    // prediction period (a multiple of the step length)
  // The inputs' smoothing over each agent's observed 2 s (SampleParams::input_smoothing): bidirectional as the
  // datasets the model was trained on (default), or the forward filter alone.
  labeler::SmoothingMode input_smoothing = labeler::SmoothingMode::bidirectional;
  std::optional<std::uint64_t> seed;  // default: the scenario's
  std::optional<double> duration_s;   // default: the scenario's
  std::filesystem::path out;
  unsigned threads = 2;  // LibTorch threads
  bool video = true;
  bool sumo_warnings = false;                           // SUMO prints its warnings (teleports...) on stderr
  std::function<void(const ReplayProgress&)> progress;  // about once per simulated second, and per stage
  // The ego under a policy (--ego-policy): its run's files ego.json, ego_series.csv, lane_changes.csv go into DIR.
  std::optional<EgoRunOptions> ego_control;
  StepHook on_step;  // another controller of the ego, if any (not with ego_control)
  // The open-loop companions' causal filter (open_loop.hpp): metrics.json "open_loop", report.md, open_loop.png.
  HysteresisThresholds hysteresis;

  void validate() const;  // ConfigError naming the option
};

// What the run did, for the command's last lines (the rest is in DIR).
struct ReplaySummary {
  std::string ego_id;  // empty with --ego none (or when auto found none)
  double simulated_s = 0;
  double wall_s = 0;
  double real_time_factor = 0;  // simulated s per wall s, the whole loop (simulation, recording, prediction)
  double prediction_share = 0;  // share of the loop's wall time spent building samples and running the network
  std::size_t predictions = 0;
  std::size_t skipped_short = 0;
  std::optional<double> mean_ap_truth;    // against the SUMO truth
  std::optional<double> mean_ap_labeler;  // against the labeler's labels of the whole noisy recording
  std::filesystem::path video;            // the MP4 or the frames folder; empty without video
  std::optional<EgoRunReport> ego_run;    // with ego_control: what DIR/ego.json holds
};

// The whole command. ConfigError / InputError before SUMO starts for bad options, a missing model or scenario, an
// output folder that is or holds an input.
ReplaySummary run_replay(const ReplayOptions& options);

}  // namespace actseq::replay
