// actseq eval | baseline: score predictions of a dataset split (the paper's Tables II and III), and write a
// baseline's predictions file. actseq-torch compiles it too, for eval --model (the network predicts the split).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/pipeline/prediction_eval.hpp"
#include "actseq/predictor/predictions.hpp"
#include "commands.hpp"
#include "option_ranges.hpp"
#ifdef ACTSEQ_HAVE_PIPELINE_TORCH
#include "actseq/training/train_model.hpp"
#include "predict_progress.hpp"
#endif

namespace actseq::cli {

namespace {

// --baseline knn|random [--k K] --train DS [--train-split S] | --baseline map, shared by both commands.
struct BaselineArgs {
  std::string kind;  // empty: no baseline asked for
  std::optional<std::size_t> k;
  std::string train;
  std::string train_split = "train";

  void add_to(CLI::App& cmd, bool required) {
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

  pipeline::BaselineSpec spec() const {
    if (kind == "map" && !train.empty()) throw ConfigError("--baseline map learns nothing: it takes no --train");
    if (kind != "map" && train.empty())
      throw ConfigError(fmt::format("--baseline {} needs --train DS (the dataset it is fitted on)", kind));
    if (k && kind != "knn") throw ConfigError("--k is for --baseline knn");
    pipeline::BaselineSpec s;
    s.kind = kind == "random" ? pipeline::BaselineSpec::Kind::random
             : kind == "map"  ? pipeline::BaselineSpec::Kind::map
                              : pipeline::BaselineSpec::Kind::knn;
    s.k = k.value_or(9);
    s.train_dataset = train;
    s.train_split = train_split;
    s.validate();
    return s;
  }
};

struct EvalArgs {
  std::string data;
  std::string split = "test";
  std::string predictions;
  BaselineArgs baseline;
  std::string model;
  std::string truth = "auto";
  std::string ordered_truth;
  std::string map_prefix;
  unsigned threads = 0;
  std::string out;
};

struct BaselineCommandArgs {
  BaselineArgs baseline;
  std::string data;
  std::string split = "test";
  unsigned threads = 0;
  std::string out;
};

void run_eval(const EvalArgs& args) {
  // Where the predictions come from: exactly one source.
  const int sources =
      (args.predictions.empty() ? 0 : 1) + (args.baseline.kind.empty() ? 0 : 1) + (args.model.empty() ? 0 : 1);
  if (sources != 1)
    throw ConfigError("give exactly one of --predictions FILE, --baseline knn|random|map or --model MODEL_DIR");
#ifndef ACTSEQ_HAVE_PIPELINE_TORCH
  // The light actseq hands `eval --model` to actseq-torch before parsing (handover.cpp); this is the backstop.
  if (!args.model.empty()) throw ConfigError("eval --model is run by actseq-torch, not by this binary");
#endif
  IoPaths()
      .input_folder("--data", args.data)
      .input_folder("--train", args.baseline.train)
      .input_folder("--model", args.model)
      .input_file("--predictions", args.predictions)
      .input_file("--ordered-truth", args.ordered_truth)
      .output_folder("--out", args.out, FolderWrite::replaced)
      .check();
  pipeline::PredictionEvalOptions options;
  options.split = args.split;
  options.truth = args.truth == "sumo" ? pipeline::EvalTruth::sumo : pipeline::EvalTruth::automatic;
  if (!args.ordered_truth.empty()) options.ordered_truth = args.ordered_truth;
  options.map_prefix = args.map_prefix;
  options.threads = args.threads;
  options.validate();

  const data::DatasetReader reader(args.data);
  std::optional<predictor::Predictions> made;
  predictor::Predictions read;
  if (!args.baseline.kind.empty()) {
    made = pipeline::run_baseline(args.baseline.spec(), reader, args.split, args.threads);
#ifdef ACTSEQ_HAVE_PIPELINE_TORCH
  } else if (!args.model.empty()) {
    made = training::predict_split(args.model, reader, args.split, resolve_thread_count(args.threads),
                                   training::PredictOptions{}.batch_size, predict_progress_printer());
#endif
  } else {
    read = predictor::read_predictions(args.predictions);
  }
  const predictor::Predictions& predictions = made ? *made : read;
  const pipeline::PredictionEvalResult result = pipeline::evaluate_predictions(reader, predictions, options);
  pipeline::write_prediction_eval(result, reader, options, args.out, made ? &*made : nullptr);

  const auto percent = [](std::optional<double> v) { return v ? fmt::format("{:.1f}", 100 * *v) : std::string("-"); };
  fmt::print("{} on {} ({} samples, {} truth): mAP {} %, top-1 {} %, top-2 {} %, top-3 {} % ({} sequences)\n",
             result.source, args.split, result.samples, args.truth, percent(result.steps.mean_ap),
             percent(result.sequences.total.accuracy(1)), percent(result.sequences.total.accuracy(2)),
             percent(result.sequences.total.accuracy(3)), result.sequences_scored);
  fmt::print("wrote {} (metrics.json, report.md, figures)\n", args.out);
}

void run_baseline_command(const BaselineCommandArgs& args) {
  IoPaths()
      .input_folder("--data", args.data)
      .input_folder("--train", args.baseline.train)
      .output_file("--out", args.out)
      .check();
  validate_thread_count(args.threads, "--threads");
  const pipeline::BaselineSpec spec = args.baseline.spec();
  const data::DatasetReader reader(args.data);
  const predictor::Predictions predictions = pipeline::run_baseline(spec, reader, args.split, args.threads);
  predictor::write_predictions(predictions, args.out);
  fmt::print("wrote {}: {} predictions of {} samples of split '{}'\n", args.out, predictions.header.source,
             predictions.size(), args.split);
}

}  // namespace

void register_eval_command(CLI::App& app) {
  auto eval_args = std::make_shared<EvalArgs>();
  CLI::App* eval_cmd = app.add_subcommand(
      "eval",
      "Score predictions of a dataset split: AP per class and mAP over every (sample, future step) pair (the "
      "paper's Table II), top-1/2/3 accuracy of the decoded ordered sequences overall and per sequence (Table III), "
      "confusion matrices, precision-recall curves and calibration. Writes OUT/metrics.json, OUT/report.md and the "
      "figures (PNG with CSV); OUT is replaced as a whole.");
  eval_cmd->add_option("--data", eval_args->data, "Dataset folder to evaluate on")->required();
  eval_cmd->add_option("--split", eval_args->split, "Split to evaluate (default test)");
  eval_cmd->add_option("--predictions", eval_args->predictions,
                       "Predictions file of that split (actseq predict, actseq baseline)");
  eval_args->baseline.add_to(*eval_cmd, false);
  // Listed by the light actseq too, which hands `eval --model` over to actseq-torch: one help text for both.
  eval_cmd->add_option("--model", eval_args->model,
                       "Model folder (config.json + weights.pt, actseq train): the network predicts the split "
                       "(LibTorch; run by actseq-torch)");
  eval_cmd
      ->add_option("--truth", eval_args->truth,
                   "Truth to score against: auto (the automatic labels, default) or sumo (the simulator's; "
                   "SUMO datasets only)")
      ->check(CLI::IsMember({"auto", "sumo"}));
  eval_cmd->add_option("--ordered-truth", eval_args->ordered_truth,
                       "CSV SAMPLE_ID,ORDERED (e.g. run-3/veh12@104.500,c;ll;c): score top-N on these hand-made "
                       "sequences only");
  eval_cmd->add_option("--maps", eval_args->map_prefix,
                       "Score only the samples whose map key starts with this, e.g. irregular- (one SUMO scenario's "
                       "share of the split; the predictions still cover the whole split)");
  eval_cmd->add_option("--threads", eval_args->threads, "Threads (0 = all cores)")->check(threads_range());
  eval_cmd->add_option("--out", eval_args->out, "Output folder")->required();
  eval_cmd->callback([eval_args] { run_eval(*eval_args); });
}

void register_baseline_command(CLI::App& app) {
  auto base = std::make_shared<BaselineCommandArgs>();
  CLI::App* base_cmd = app.add_subcommand(
      "baseline",
      "Run a baseline (k-NN or random, fitted on a training split; or the map heuristic) and write its predictions "
      "of a dataset split as a predictions file, for actseq eval --predictions.");
  base->baseline.add_to(*base_cmd, true);
  base_cmd->add_option("--data", base->data, "Dataset folder to predict")->required();
  base_cmd->add_option("--split", base->split, "Split to predict (default test)");
  base_cmd->add_option("--threads", base->threads, "Threads (0 = all cores)")->check(threads_range());
  base_cmd->add_option("--out", base->out, "Predictions file to write (preds.bin)")->required();
  base_cmd->callback([base] { run_baseline_command(*base); });
}

}  // namespace actseq::cli
