// The options of `actseq eval` and `actseq baseline`, and eval's request and result lines.
#include "eval_args.hpp"

#include <fmt/format.h>

#include "actseq/core/error.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

void BaselineArgs::add_to(CLI::App& cmd, bool required) {
  auto* option = cmd.add_option("--baseline", kind,
                                "Baseline to run: knn (the paper's k-NN), random (the training split's class "
                                "shares) or map (lane-graph rules, no training)")
                     ->check(CLI::IsMember({"knn", "random", "map"}));
  if (required) option->required();
  cmd.add_option("--k", k, "Neighbours of the k-NN baseline (default 9; the paper: 9, 50, 100)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{100000}));
  cmd.add_option("--train", train, "Dataset whose training split the baseline is fitted on");
  cmd.add_option("--train-split", train_split, "Split of --train to fit (default train)");
}

pipeline::BaselineSpec BaselineArgs::spec() const {
  pipeline::BaselineSpec s;
  s.kind = kind == "random" ? pipeline::BaselineSpec::Kind::random
           : kind == "map"  ? pipeline::BaselineSpec::Kind::map
                            : pipeline::BaselineSpec::Kind::knn;
  s.k = k;
  s.train_dataset = train;
  s.train_split = train_split;
  return s;
}

void add_eval_options(CLI::App& eval, EvalArgs& args) {
  eval.add_option("--data", args.data, "Dataset folder to evaluate on")->required();
  eval.add_option("--split", args.split, "Split to evaluate (default test)");
  eval.add_option("--predictions", args.predictions,
                  "Predictions file of that split (actseq predict, actseq baseline)");
  args.baseline.add_to(eval, false);
  eval.add_option("--model", args.model,
                  "Model folder (config.json + weights.pt from actseq train, or torchscript.json + torchscript.pt): "
                  "the network predicts the split (LibTorch; run by actseq-torch)");
  eval.add_flag("--no-calibration", args.no_calibration,
                "With --model: the network's plain softmax, without the folder's calibration.json");
  eval.add_option("--truth", args.truth,
                  "Truth to score against: auto (the automatic labels, default) or sumo (the simulator's; "
                  "SUMO datasets only)")
      ->check(CLI::IsMember({"auto", "sumo"}));
  eval.add_option("--ordered-truth", args.ordered_truth,
                  "CSV SAMPLE_ID,ORDERED (e.g. run-3/veh12@104.500,c;ll;c): score top-N on these hand-made "
                  "sequences only");
  eval.add_option("--maps", args.map_prefix,
                  "Score only the samples whose map key starts with this, e.g. irregular- (one SUMO scenario's "
                  "share of the split; the predictions still cover the whole split)");
  eval.add_option("--sequence-actions", args.sequence_actions,
                  "3: also decode ordered sequences of up to three actions (c,tr,c ...; extra Table III rows, "
                  "beyond the paper); 2: the paper's decoder only (default). Headline top-N is always the paper's")
      ->check(CLI::IsMember({std::size_t{2}, std::size_t{3}}));
  eval.add_option("--bootstrap", args.bootstrap,
                  "Resample the vehicles N times for 95 % intervals of mAP, AP and top-1 (e.g. 1000; 0 = off, "
                  "default). Vehicles, not samples: one vehicle's windows are not independent")
      ->check(CLI::Range(std::size_t{0}, pipeline::kMaxBootstrapResamples));
  eval.add_option("--bootstrap-seed", args.bootstrap_seed, "Seed of the vehicle resampling (default 1)");
  eval.add_option("--threads", args.threads, "Threads (0 = all cores)")->check(threads_range());
  eval.add_option("--out", args.out, "Output folder")->required();
}

pipeline::PredictionEvalRequest eval_request(const EvalArgs& args) {
  const int sources =
      (args.predictions.empty() ? 0 : 1) + (args.baseline.kind.empty() ? 0 : 1) + (args.model.empty() ? 0 : 1);
  if (sources != 1)
    throw ConfigError("give exactly one of --predictions FILE, --baseline knn|random|map or --model MODEL_DIR");
  // Nothing would read it (before, its folder only took part in the output-inside-input check).
  if (args.baseline.kind.empty() && !args.baseline.train.empty())
    throw ConfigError("--train is for --baseline knn|random (the dataset the baseline is fitted on)");
  if (args.no_calibration && args.model.empty())
    throw ConfigError("--no-calibration is for --model (a predictions file or a baseline has no calibration)");
  pipeline::PredictionEvalRequest request;
  request.dataset = args.data;
  if (!args.baseline.kind.empty())
    request.source = args.baseline.spec();
  else if (!args.model.empty())
    request.source = pipeline::TrainedModel{args.model, !args.no_calibration};
  else
    request.source = pipeline::PredictionsFile{args.predictions};
  pipeline::PredictionEvalOptions& options = request.options;
  options.split = args.split;
  options.truth = args.truth == "sumo" ? pipeline::EvalTruth::sumo : pipeline::EvalTruth::automatic;
  if (!args.ordered_truth.empty()) options.ordered_truth = args.ordered_truth;
  options.map_prefix = args.map_prefix;
  options.sequence_actions = args.sequence_actions;
  options.bootstrap = args.bootstrap;
  options.bootstrap_seed = args.bootstrap_seed;
  options.threads = args.threads;
  request.out = args.out;
  return request;
}

void print_eval(const pipeline::PredictionEvalResult& result, const EvalArgs& args) {
  const auto percent = [](std::optional<double> v) { return v ? fmt::format("{:.1f}", 100 * *v) : std::string("-"); };
  fmt::print("{} on {} ({} samples, {} truth): mAP {} %, top-1 {} %, top-2 {} %, top-3 {} % ({} sequences)\n",
             result.source, args.split, result.samples, args.truth, percent(result.steps.mean_ap),
             percent(result.sequences.total.accuracy(1)), percent(result.sequences.total.accuracy(2)),
             percent(result.sequences.total.accuracy(3)), result.sequences_scored);
  fmt::print("wrote {} (metrics.json, report.md, figures)\n", args.out);
}

}  // namespace actseq::cli
