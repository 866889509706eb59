// The replay's non-network predictors: always cruise, the map heuristic on the replay's lane graph, k-NN.
#include "actseq/replay/replay_predictors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>

#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"

namespace actseq::replay {

namespace {

struct KindName {
  PredictorKind kind;
  const char* name;
};
constexpr std::array<KindName, 4> kKindNames = {{{PredictorKind::network, "network"},
                                                 {PredictorKind::map_heuristic, "map-heuristic"},
                                                 {PredictorKind::knn, "knn"},
                                                 {PredictorKind::cruise, "cruise"}}};

}  // namespace

std::optional<PredictorKind> parse_predictor_kind(std::string_view text) {
  for (const KindName& k : kKindNames)
    if (text == k.name) return k.kind;
  return std::nullopt;
}

const char* predictor_kind_name(PredictorKind kind) {
  for (const KindName& k : kKindNames)
    if (k.kind == kind) return k.name;
  throw InternalError("replay: unknown predictor kind");
}

void PredictorChoice::validate() const {
  if (kind == PredictorKind::knn) {
    if (knn_data.empty())
      throw ConfigError("--predictor knn needs --knn-data DIR (the dataset folder it is fitted on)");
    knn.validate();
    if (knn_split.empty()) throw ConfigError("replay: k-NN needs the name of the split it is fitted on");
  } else if (!knn_data.empty()) {
    throw ConfigError(fmt::format("--knn-data is only for --predictor knn (not {})", predictor_kind_name(kind)));
  }
  if (kind == PredictorKind::map_heuristic) map.validate();
}

void CruisePredictor::predict(const data::Sample& /*sample*/, std::span<float> out) const {
  if (out.size() != steps_ * data::action_count)
    throw InternalError(fmt::format("cruise: output of {} values for {} steps", out.size(), steps_));
  std::ranges::fill(out, 0.0F);
  for (std::size_t k = 0; k < steps_; ++k)
    out[(k * data::action_count) + static_cast<std::size_t>(data::Action::cruise)] = 1.0F;
}

LaneGraphHeuristic::LaneGraphHeuristic(const map::LaneGraph& graph, predictor::MapHeuristicParams params,
                                       std::size_t steps, double step_s)
    : graph_(graph), params_(params), steps_(steps), step_s_(step_s) {
  params_.validate();
}

void LaneGraphHeuristic::predict(const data::Sample& sample, std::span<float> out) const {
  if (out.size() != steps_ * data::action_count)
    throw InternalError(fmt::format("map heuristic: output of {} values for {} steps", out.size(), steps_));
  predictor::map_heuristic_predict(sample, graph_, params_, step_s_, out);
}

std::unique_ptr<predictor::SamplePredictor> fit_knn(const PredictorChoice& choice, std::size_t steps) {
  choice.validate();
  const data::DatasetReader reader(choice.knn_data);
  if (!reader.has_split(choice.knn_split))
    throw ConfigError(
        fmt::format("--knn-data {}: no split '{}' to fit k-NN on", choice.knn_data.string(), choice.knn_split));
  auto knn =
      std::make_unique<predictor::KnnBaseline>(predictor::KnnBaseline::fit(reader, choice.knn_split, choice.knn));
  if (knn->steps() != steps)
    throw ConfigError(fmt::format("--knn-data {}: its samples have {} future steps, the replay predicts {}",
                                  choice.knn_data.string(), knn->steps(), steps));
  return knn;
}

}  // namespace actseq::replay
