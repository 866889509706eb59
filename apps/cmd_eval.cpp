// actseq eval | baseline: score predictions of a dataset split (the paper's Tables II and III), from a predictions
// file or a baseline run now, and write a baseline's predictions file. `eval --model` is actseq-torch's
// (cmd_eval_model.cpp), handed over before parsing.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <variant>

#include "actseq/core/error.hpp"
#include "actseq/pipeline/prediction_eval.hpp"
#include "actseq/predictor/predictions.hpp"
#include "commands.hpp"
#include "eval_args.hpp"
#include "option_ranges.hpp"

namespace actseq::cli {

namespace {

struct BaselineCommandArgs {
  BaselineArgs baseline;
  std::string data;
  std::string split = "test";
  unsigned threads = 0;
  std::string out;
};

void run_eval(const EvalArgs& args) {
  const pipeline::PredictionEvalRequest request = eval_request(args);
  // The light actseq hands `eval --model` to actseq-torch before parsing (handover.cpp); this is the backstop.
  if (std::holds_alternative<pipeline::TrainedModel>(request.source))
    throw ConfigError("eval --model is run by actseq-torch, not by this binary");
  print_eval(pipeline::run_prediction_eval(request), args);
}

void run_baseline_command(const BaselineCommandArgs& args) {
  const predictor::Predictions predictions =
      pipeline::write_baseline_predictions({args.baseline.spec(), args.data, args.split, args.threads, args.out});
  fmt::print("wrote {}: {} predictions of {} samples of split '{}'\n", args.out, predictions.header.source,
             predictions.size(), args.split);
}

}  // namespace

void register_eval_command(CLI::App& eval) {
  auto args = std::make_shared<EvalArgs>();
  add_eval_options(eval, *args);
  eval.callback([args] { run_eval(*args); });
}

void register_baseline_command(CLI::App& command) {
  auto base = std::make_shared<BaselineCommandArgs>();
  base->baseline.add_to(command, true);
  command.add_option("--data", base->data, "Dataset folder to predict")->required();
  command.add_option("--split", base->split, "Split to predict (default test)");
  command.add_option("--threads", base->threads, "Threads (0 = all cores)")->check(threads_range());
  command.add_option("--out", base->out, "Predictions file to write (preds.bin)")->required();
  command.callback([base] { run_baseline_command(*base); });
}

}  // namespace actseq::cli
