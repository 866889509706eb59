// `actseq eval` and `actseq baseline`: predictions of one dataset split (read from a predictions file, or made now
// by a baseline) scored against the split's automatic labels or SUMO truth, and the evaluation folder:
//
//   OUT/metrics.json        mean_ap, ap{c,tl,tr,ll,lr}, top1, top2, top3, maneuvers{count, top1, top2, top3} (the
//                           samples whose truth is not plain cruise), per_sequence{seq: {count, top1, top2, top3}},
//                           ece{c,...}, mean_ece, and what was scored (dataset, hash, split, source, truth); with
//                           --sequence-actions 3 three_action_decoder{the same top-N keys}; with --bootstrap N
//                           bootstrap{resamples, vehicles, confidence, mean_ap, ap{..}, top1, maneuver_top1: [low,
//                           high]}
//   OUT/report.md           Table II row (AP per class, mAP) and Table III (top-N per sequence with >= 10 samples),
//                           the three-action decoder's rows and the spread over vehicles when asked for
//   OUT/sequences.csv       top-N per truth sequence, every sequence
//   OUT/samples.csv         per scored sample: position, id, truth, top-1/2/3 sequences, the rank that hit (0: none)
//   OUT/pr_curves.png/.csv, OUT/reliability.png + calibration.csv, OUT/confusion_top1.png/.csv,
//   OUT/confusion_top2.png/.csv
//   OUT/predictions.bin     the scored predictions, when a baseline made them (so they can be scored again)
//
// All of OUT is staged and swapped in at the end: a failed evaluation leaves an older OUT untouched.
// Accuracies and AP are fractions in metrics.json (an AP is null for a class that never occurs in the truth; mean_ap
// averages the others), percent in report.md.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/eval/bootstrap.hpp"
#include "actseq/eval/prediction_metrics.hpp"
#include "actseq/predictor/ordered_sequences.hpp"
#include "actseq/predictor/predictions.hpp"

namespace actseq::pipeline {

enum class EvalTruth { automatic, sumo };  // the labeler's future labels, or the simulator's (SUMO datasets)

// A baseline: random and k-NN are fitted on a training split (predictor/baselines.hpp); the map heuristic
// (predictor/map_heuristic.hpp) learns nothing and reads the maps of the dataset it predicts.
struct BaselineSpec {
  enum class Kind { random, knn, map };
  static constexpr std::size_t kDefaultK = 9;  // the paper's smallest k
  Kind kind = Kind::knn;
  std::optional<std::size_t> k;         // k-NN only (default kDefaultK)
  std::filesystem::path train_dataset;  // random, k-NN: its `train_split` is fitted
  std::string train_split = "train";
  // ConfigError (naming --baseline, --train, --k) for a missing (random, k-NN) or needless (map) training dataset, a
  // k for another kind than k-NN, a bad k or training split name.
  void validate() const;
};

// Fits the baseline (random, k-NN) and predicts every sample of `split` (threads: 0 = all cores).
predictor::Predictions run_baseline(const BaselineSpec& spec, const data::DatasetReader& reader,
                                    const std::string& split, unsigned threads = 0);

// `actseq baseline`: a baseline's predictions of one dataset split, written as a predictions file.
struct BaselineRequest {
  BaselineSpec spec;
  std::filesystem::path dataset;
  std::string split = "test";
  unsigned threads = 0;       // 0 = all cores
  std::filesystem::path out;  // predictions file (predictor/predictions.hpp), written atomically
};

// Checks the paths (--data, --train, --out: no output replaces an input) and options before any work, fits and runs
// the baseline, writes its predictions. Returns them (their source and count are what the command prints).
predictor::Predictions write_baseline_predictions(const BaselineRequest& request);

// Hand-made ordered sequences (the paper's annotated test set): CSV "SAMPLE_ID,ORDERED", e.g.
// "run-3/veh12@104.500,c;ll;c" (data::sample_id; actions separated by ';'); an optional header line
// "SAMPLE_ID,ORDERED" (any case); blank lines skipped. InputError naming the file and line for a malformed line,
// an unknown action, an action repeated next to itself, or a sample id given twice; InputError for a file without a
// sample.
std::map<std::string, eval::ActionSequence> read_ordered_truth(const std::filesystem::path& path);

inline constexpr std::size_t kMaxBootstrapResamples = 100000;

struct PredictionEvalOptions {
  std::string split = "test";
  EvalTruth truth = EvalTruth::automatic;
  std::optional<std::filesystem::path> ordered_truth;  // top-N over these samples only, against these sequences
  // Score only the samples whose map key starts with this (a SUMO dataset's map keys are "<scenario>-seed-<n>...":
  // one scenario's share of the split, e.g. for a model trained without that scenario). Empty: every sample.
  std::string map_prefix;
  // 3: also score the three-action decoder (extra Table III rows, beyond the paper; 2 % of SUMO futures are
  // c, tr, c and the like). 2: the paper's decoder only. The headline top-N is always the paper's decoder.
  std::size_t sequence_actions = predictor::kPaperSequenceActions;
  // Vehicles resampled for the spread of mAP, AP and top-1 (eval/bootstrap.hpp); 0: no spread.
  std::size_t bootstrap = 0;
  std::uint64_t bootstrap_seed = 1;
  unsigned threads = 0;
  void validate() const;
};

// One scored sample's ordered sequences: the truth and the decoder's best three (samples.csv; finding failures).
struct SampleOutcome {
  std::size_t position = 0;  // in the split
  std::string id;            // data::sample_id
  eval::ActionSequence truth;
  std::vector<eval::ActionSequence> ranked;  // best first
};

struct PredictionEvalResult {
  std::string source;                // the predictions' model or baseline
  std::size_t samples = 0;           // scored (those of map_prefix when it is set)
  std::size_t sequences_scored = 0;  // the ordered-truth samples, or every sample
  eval::StepMetrics steps;
  eval::SequenceMetrics sequences;
  std::optional<eval::SequenceMetrics> sequences_three_actions;  // sequence_actions 3: the three-action decoder
  std::optional<eval::BootstrapSpread> spread;                   // bootstrap > 0
  std::vector<SampleOutcome> outcomes;  // every sample whose sequence is scored, in split order
};

// Scores `predictions` against `reader`'s split. ConfigError when the predictions are of another dataset (content
// hash) or split, do not cover every sample of the split exactly once, or have other steps than the dataset; when
// SUMO truth is asked of a dataset (or a sample) without it, or when no sample has the map prefix; InputError (file and
// line) when the ordered truth names a sample that is not in the split.
PredictionEvalResult evaluate_predictions(const data::DatasetReader& reader, const predictor::Predictions& predictions,
                                          const PredictionEvalOptions& options);

nlohmann::json metrics_json(const PredictionEvalResult& result, const data::DatasetReader& reader,
                            const PredictionEvalOptions& options);
// The scores parts of metrics.json, also used by `actseq replay`: pairs, positives, mean_ap, ap_classes, ap, ece,
// mean_ece; and top1, top2, top3, per_sequence.
nlohmann::json step_metrics_json(const eval::StepMetrics& steps);
nlohmann::json sequence_metrics_json(const eval::SequenceMetrics& sequences);

// Writes the folder above into `out` (staged, swapped in whole). `made_predictions`: written as predictions.bin.
void write_prediction_eval(const PredictionEvalResult& result, const data::DatasetReader& reader,
                           const PredictionEvalOptions& options, const std::filesystem::path& out,
                           const predictor::Predictions* made_predictions = nullptr);

// Where the predictions to score come from: a predictions file (actseq predict, actseq baseline), a baseline run now,
// or a trained model run now (LibTorch: training::run_prediction_eval runs that one).
struct PredictionsFile {
  std::filesystem::path path;
};
struct TrainedModel {
  std::filesystem::path folder;  // config.json + weights.pt (actseq train)
  bool calibrated = true;        // apply the folder's calibration.json (false: --no-calibration)
};
using PredictionSource = std::variant<PredictionsFile, BaselineSpec, TrainedModel>;

// `actseq eval`: a dataset split, where its predictions come from, and the evaluation folder to write.
struct PredictionEvalRequest {
  std::filesystem::path dataset;
  PredictionSource source;
  PredictionEvalOptions options;
  std::filesystem::path out;  // replaced as a whole
};

// How a trained model predicts every sample of a split (threads: 0 = all cores); pipeline does not link LibTorch, so
// training::run_prediction_eval passes one.
using ModelPredictor =
    std::function<predictor::Predictions(const std::filesystem::path& model, const data::DatasetReader& dataset,
                                         const std::string& split, unsigned threads)>;

// The whole evaluation: checks the paths (no input inside OUT) and options before any work, reads the predictions
// or makes them (the baseline, or `model_predictor` for a TrainedModel), scores them and writes OUT as
// write_prediction_eval does (the made predictions as predictions.bin). A TrainedModel source without a
// model_predictor is an InternalError (a caller's bug).
PredictionEvalResult run_prediction_eval(const PredictionEvalRequest& request,
                                         const ModelPredictor& model_predictor = {});

}  // namespace actseq::pipeline
