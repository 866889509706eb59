// The options of `actseq eval`, declared once for both binaries that run it (the light actseq: a predictions file or a
// baseline; actseq-torch: --model too), so that `eval --help` is one text; and the baseline options `actseq baseline`
// shares.
#pragma once

#include <CLI/CLI.hpp>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "actseq/pipeline/prediction_eval.hpp"

namespace actseq::cli {

// --baseline knn|random [--k K] --train DS [--train-split S] | --baseline map.
struct BaselineArgs {
  std::string kind;  // empty: no baseline asked for
  std::optional<std::size_t> k;
  std::string train;
  std::string train_split = "train";

  void add_to(CLI::App& cmd, bool required);
  pipeline::BaselineSpec spec() const;  // not validated (BaselineSpec::validate)
};

struct EvalArgs {
  std::string data;
  std::string split = "test";
  std::string predictions;
  BaselineArgs baseline;
  std::string model;
  bool no_calibration = false;  // with --model
  std::string truth = "auto";
  std::string ordered_truth;
  std::string map_prefix;
  std::size_t sequence_actions = 2;
  std::size_t bootstrap = 0;
  std::uint64_t bootstrap_seed = 1;
  unsigned threads = 0;
  std::string out;
};

void add_eval_options(CLI::App& eval, EvalArgs& args);

// ConfigError unless exactly one source (--predictions, --baseline, --model) is given.
pipeline::PredictionEvalRequest eval_request(const EvalArgs& args);

// The evaluation's lines on stdout: the scores, and where they were written.
void print_eval(const pipeline::PredictionEvalResult& result, const EvalArgs& args);

}  // namespace actseq::cli
