// The predictors a replay can run besides the network (`actseq replay --predictor`, issue #21's arms): the map
// heuristic on the scenario's lane graph, k-NN fitted on a dataset folder, and "always cruise". Each reads the same
// online samples the network's rasters are drawn from and gives the same 30 x 5 probabilities, so predictions.csv,
// metrics.json and the ego policy `prediction` treat them like the network.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "actseq/data/sample.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/predictor/baselines.hpp"
#include "actseq/predictor/map_heuristic.hpp"

namespace actseq::replay {

enum class PredictorKind { network, map_heuristic, knn, cruise };

// "network", "map-heuristic", "knn", "cruise" (the --predictor values); nullopt for anything else.
std::optional<PredictorKind> parse_predictor_kind(std::string_view text);
const char* predictor_kind_name(PredictorKind kind);

// Which predictor a replay runs and what it needs besides the scenario.
struct PredictorChoice {
  PredictorKind kind = PredictorKind::network;  // the model folder's network (ReplayOptions::model, load_model)
  std::filesystem::path knn_data;               // knn: the dataset folder whose split `knn_split` it is fitted on
  std::string knn_split = "train";
  predictor::KnnParams knn;
  predictor::MapHeuristicParams map;
  void validate() const;  // ConfigError naming the option (--knn-data for knn without a dataset, ...)
};

// Every step cruise with probability 1: the arm that never predicts a maneuver (the ego never opens a gap for it).
class CruisePredictor final : public predictor::SamplePredictor {
 public:
  explicit CruisePredictor(std::size_t steps) : steps_(steps) {}
  std::string name() const override { return "cruise"; }
  std::size_t steps() const override { return steps_; }
  void predict(const data::Sample& sample, std::span<float> out) const override;

 private:
  std::size_t steps_;
};

// predictor::map_heuristic_predict on one lane graph (the replay's map), for samples of that map only.
class LaneGraphHeuristic final : public predictor::SamplePredictor {
 public:
  // Keeps a reference to `graph`.
  LaneGraphHeuristic(const map::LaneGraph& graph, predictor::MapHeuristicParams params, std::size_t steps,
                     double step_s);
  std::string name() const override { return "map"; }
  std::size_t steps() const override { return steps_; }
  void predict(const data::Sample& sample, std::span<float> out) const override;

 private:
  const map::LaneGraph& graph_;
  predictor::MapHeuristicParams params_;
  std::size_t steps_;
  double step_s_;
};

// k-NN fitted on split `choice.knn_split` of `choice.knn_data` (reads the whole split), for `steps` future steps.
// ConfigError naming --knn-data when the folder lacks the split, has fewer samples than k or another number of
// future steps; the dataset reader's InputError when the folder is no dataset.
std::unique_ptr<predictor::SamplePredictor> fit_knn(const PredictorChoice& choice, std::size_t steps);

}  // namespace actseq::replay
