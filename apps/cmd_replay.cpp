// actseq replay (actseq-replay): online predictions inside a running SUMO simulation, scored and rendered.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/render/replay_video.hpp"
#include "actseq/replay/replay.hpp"
#include "commands.hpp"
#include "ego_options.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {
namespace {

struct ReplayArgs {
  std::string scenario;
  std::string model;
  std::string predictor = "network";
  std::string knn_data;
  std::size_t knn_k = predictor::KnnParams{}.k;
  std::string hysteresis = "0.6,0.4";  // ON,OFF of the open-loop companions' filter
  std::string ego;
  double radius_m = 50.0;
  double every_s = 0.5;
  std::string input_smoothing = "window";
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  std::string out;
  unsigned threads = 2;
  bool no_video = false;
  bool quiet = false;
  bool sumo_warnings = false;
  bool no_calibration = false;
  EgoCliArgs ego_control;  // --ego-policy and the gap opening's parameters (ego_options.hpp)
};

// Progress on stderr at most once per wall-clock second (and at each stage's end): the simulation's time and speed,
// then the video's progress bar.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet) : quiet_(quiet), last_(Clock::now()) {}
  void operator()(const replay::ReplayProgress& p) {
    if (quiet_) return;
    const auto now = Clock::now();
    const bool stage_end = (p.stage == "simulate" && p.sim_time_s >= p.end_s - 1e-9) ||
                           (p.stage == "render" && p.frames_done == p.frames_total) || p.stage == "score";
    if (!stage_end && now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    if (p.stage == "simulate")
      std::fprintf(stderr,
                   "replay: t=%.0f/%.0f s, %zu predictions (%zu skipped: vehicles seen < 2 s), real-time factor %.2f\n",
                   p.sim_time_s, p.end_s, p.predictions, p.skipped_short, p.real_time_factor);
    else if (p.stage == "score")
      std::fprintf(stderr, "replay: scoring %zu predictions against the SUMO truth and the labeler\n", p.predictions);
    else
      std::fprintf(stderr, "replay: video %s\n", render::format_progress_bar(p.frames_done, p.frames_total).c_str());
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_;
  Clock::time_point last_;
};

std::string percent(std::optional<double> v) { return v ? fmt::format("{:.1f} %", 100 * *v) : std::string("-"); }

// "ON,OFF" of --hysteresis; ConfigError naming the option.
replay::HysteresisThresholds parse_hysteresis(const std::string& text) {
  const std::size_t comma = text.find(',');
  const std::optional<double> on = parse_finite_double(trim(std::string_view(text).substr(0, comma)));
  const std::optional<double> off =
      comma == std::string::npos ? std::nullopt : parse_finite_double(trim(std::string_view(text).substr(comma + 1)));
  if (!on || !off) throw ConfigError(fmt::format("--hysteresis '{}': expected ON,OFF (e.g. 0.6,0.4)", text));
  replay::HysteresisThresholds h{*on, *off};
  h.validate();
  return h;
}

void run_command(const ReplayArgs& args) {
  replay::ReplayOptions options;
  options.scenario = args.scenario;
  options.model = args.model;
  const std::optional<replay::PredictorKind> kind = replay::parse_predictor_kind(args.predictor);
  if (!kind)
    throw ConfigError(fmt::format("--predictor {}: expected network, map-heuristic, knn or cruise", args.predictor));
  options.predictor.kind = *kind;
  options.predictor.knn_data = args.knn_data;
  options.predictor.knn.k = args.knn_k;
  options.hysteresis = parse_hysteresis(args.hysteresis);
  if (*kind != replay::PredictorKind::network && args.no_calibration)
    throw ConfigError("--no-calibration is only for --predictor network");
  // Options that would be ignored are refused by name (#24 class 6).
  if (*kind != replay::PredictorKind::knn && args.knn_k != predictor::KnnParams{}.k)
    throw ConfigError("--knn-k is only for --predictor knn");
  if (args.ego == "none" && args.radius_m != ReplayArgs{}.radius_m)
    throw ConfigError("--radius has no effect with --ego none (every vehicle is predicted)");
  options.ego = replay::EgoSelection::parse(args.ego);
  options.radius_m = args.radius_m;
  options.every_s = args.every_s;
  options.input_smoothing =
      args.input_smoothing == "forward" ? labeler::SmoothingMode::causal : labeler::SmoothingMode::bidirectional;
  options.seed = args.seed;
  options.duration_s = args.duration_s;
  options.out = args.out;
  options.threads = args.threads;
  const predictor::CalibrationUse calibration =
      args.no_calibration ? predictor::CalibrationUse::off : predictor::CalibrationUse::apply;
  options.load_model = [calibration](const std::filesystem::path& model, unsigned threads) {
    auto network = std::make_unique<predictor::Network>(predictor::Network::load(model, threads, calibration));
    if (!network->calibration_note().empty())
      std::fprintf(stderr, "actseq: note: %s\n", network->calibration_note().c_str());
    return network;
  };
  options.video = !args.no_video;
  options.sumo_warnings = args.sumo_warnings;
  auto printer = std::make_shared<ProgressPrinter>(args.quiet);
  options.progress = [printer](const replay::ReplayProgress& p) { (*printer)(p); };
  // The controlled ego's options were ignored without --ego-policy (#24 class 6): refused by name instead.
  if (args.ego_control.policy.empty()) {
    const replay::GapOpeningParams& gap = args.ego_control.gap;
    const replay::GapOpeningParams defaults;
    if (gap.cut_in_threshold != defaults.cut_in_threshold || gap.target_time_gap_s != defaults.target_time_gap_s ||
        gap.max_decel_mps2 != defaults.max_decel_mps2 || gap.max_behind_m != defaults.max_behind_m ||
        gap.geometric_adjacency != defaults.geometric_adjacency || gap.decision != defaults.decision)
      throw ConfigError(
          "the gap-opening options (--cut-in-threshold, --target-time-gap, --max-decel, --look-behind, "
          "--geometric-adjacency, --gap-decision) need --ego-policy");
    if (args.ego_control.degradation.degrades())
      throw ConfigError("--oracle-delay, --oracle-miss and --oracle-false-alarms are only for --ego-policy oracle");
    if (args.ego_control.degradation.seed != replay::OracleDegradation{}.seed)
      throw ConfigError("--oracle-seed is only for --ego-policy oracle");
  }
  options.ego_control = ego_run_options(args.ego_control);
  const replay::ReplaySummary s = replay::run_replay(options);
  if (s.ego_run && !args.quiet) print_ego_run(*s.ego_run, args.out);
  if (args.quiet) return;
  std::fprintf(stderr,
               "replay: %.0f simulated s in %.1f wall s (real-time factor %.2f, prediction %.0f %% of the time); %zu "
               "predictions, %zu skipped (vehicles seen < 2 s, counted per round); ego %s; mAP %s against the SUMO "
               "truth, %s against the "
               "labeler; wrote %s\n",
               s.simulated_s, s.wall_s, s.real_time_factor, 100 * s.prediction_share, s.predictions, s.skipped_short,
               s.ego_id.empty() ? "none" : s.ego_id.c_str(), percent(s.mean_ap_truth).c_str(),
               percent(s.mean_ap_labeler).c_str(), args.out.c_str());
}

}  // namespace

void register_replay_command(CLI::App& command) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* replay = &command;
  replay->footer(
      "Every --every seconds, every vehicle within --radius of the ego (every vehicle with --ego none) is predicted "
      "from its noisy recording so far (the recording model applied online, the dataset build's 2 s windows and "
      "smoothing over the observed samples only); a vehicle seen for less than 2 s is skipped and counted.\n"
      "--ego auto: the first vehicle that appears after 10 s of warm-up and stays on the road for 10 s; when it "
      "leaves, the next such vehicle.\n"
      "Writes, into --out (replaced as a whole at the end):\n"
      "  metrics.json     mAP, AP, top-1/2/3 against the SUMO truth and the labeler, by lead time (0-1, 1-2, 2-3 s),\n"
      "                   anticipation of lane changes and turns (p >= 0.5 before they began), counts, real-time "
      "factor\n"
      "                   and the open-loop companions (open_loop): per class lead time against false alarms\n"
      "                   per vehicle-hour over the threshold, flicker, the --hysteresis filter\n"
      "  report.md        the same as tables, with the command\n"
      "  open_loop.png    median lead time and events detected against false alarms per vehicle-hour\n"
      "  predictions.csv  VEHICLE,MADE_AT,ROUND,SEQUENCE,c1,tl1,...,lr30: every prediction, its most likely\n"
      "                   sequence and its 30 x 5 probabilities\n"
      "  video.mp4        (or frames/ as PNGs when no MP4 codec is present) unless --no-video\n"
      "  still.png        the video's frame with the most vehicles predicted to leave cruise, unless --no-video\n"
      "  sumo/            the generated SUMO inputs and logs\n"
      "Example: actseq replay --scenario scenarios/grid_town.json --model results/models/cpu --ego auto "
      "--duration 60 --out out/replay");
  replay->add_option("--scenario", args->scenario, "Scenario file (JSON, see scenarios/README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  replay
      ->add_option("--model", args->model,
                   "Model folder: actseq train's (config.json + weights.pt) or a TorchScript one (torchscript.json + "
                   "torchscript.pt, scripts/export_torchscript.py); required with --predictor network, refused "
                   "with the others")
      ->check(CLI::ExistingDirectory);
  replay
      ->add_option("--predictor", args->predictor,
                   "network: the --model folder's; map-heuristic: the lane-graph rule (predictor/map_heuristic.hpp); "
                   "knn: k-NN fitted on --knn-data; cruise: every step cruise with probability 1")
      ->capture_default_str()
      ->check(CLI::IsMember({"network", "map-heuristic", "knn", "cruise"}));
  replay
      ->add_option("--knn-data", args->knn_data,
                   "Dataset folder (actseq dataset build) whose train split k-NN is fitted on (--predictor knn)")
      ->check(CLI::ExistingDirectory);
  replay->add_option("--knn-k", args->knn_k, "Neighbours k-NN averages (--predictor knn)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{100000}));
  replay->add_flag("--no-calibration", args->no_calibration,
                   "The network's plain softmax, without the model folder's calibration.json");
  replay->add_option("--ego", args->ego, "The ego: a vehicle id, auto, or none (predict every vehicle)")->required();
  replay->add_option("--radius", args->radius_m, "Predict the vehicles within this distance of the ego, metres")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 10000.0));
  replay->add_option("--every", args->every_s, "Prediction period, seconds (a multiple of the 0.1 s step)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 60.0));
  replay
      ->add_option("--input-smoothing", args->input_smoothing,
                   "window: the smoother over each agent's observed 2 s, both ways, as the datasets the model was "
                   "trained on; forward: its forward filter alone")
      ->capture_default_str()
      ->check(CLI::IsMember({"window", "forward"}));
  replay->add_option("--seed", args->seed, "Run seed (default: the scenario's); 0 .. 4294967295")->check(seed_range());
  replay->add_option("--duration", args->duration_s, "Simulated seconds (default: the scenario's)")
      ->check(CLI::Range(0.1, kMaxDurationS));
  replay->add_option("--out", args->out, "Output folder (replaced as a whole at the end)")->required();
  replay->add_option("--threads", args->threads, "LibTorch and labeler threads")
      ->capture_default_str()
      ->check(CLI::Range(1U, kMaxThreads));
  replay
      ->add_option("--hysteresis", args->hysteresis,
                   "ON,OFF thresholds of the open-loop companions' causal alarm filter (metrics.json open_loop, "
                   "report.md): an alarm turns on at p >= ON and off below OFF")
      ->capture_default_str();
  replay->add_flag("--no-video", args->no_video, "Skip the video");
  replay->add_flag("--quiet", args->quiet, "No progress output");
  replay->add_flag("--sumo-warnings", args->sumo_warnings, "Let SUMO print its warnings (teleports, ...) on stderr");
  add_ego_options(*replay, args->ego_control);
  replay->callback([args] { run_command(*args); });
}

}  // namespace actseq::cli
