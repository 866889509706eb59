#include "actseq/labeler/lane_models.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"

namespace actseq::labeler {

namespace {

// A model by the name a config gives it. Another model is one more row here.
template <typename Model>
struct NamedModel {
  std::string_view name;
  std::unique_ptr<const Model> (*make)(const LaneAssignmentParams& params);
};

constexpr std::array kEmissionModels{
    NamedModel<EmissionModel>{"lateral_heading",
                              [](const LaneAssignmentParams& p) -> std::unique_ptr<const EmissionModel> {
                                return std::make_unique<LateralHeadingEmission>(p, LateralShape::gaussian);
                              }},
    NamedModel<EmissionModel>{"laplace_lateral_heading",
                              [](const LaneAssignmentParams& p) -> std::unique_ptr<const EmissionModel> {
                                return std::make_unique<LateralHeadingEmission>(p, LateralShape::laplace);
                              }},
};

constexpr std::array kTransitionModels{
    NamedModel<TransitionModel>{"graph",
                                [](const LaneAssignmentParams& p) -> std::unique_ptr<const TransitionModel> {
                                  return std::make_unique<GraphTransitionModel>(p);
                                }},
};

template <typename Model, std::size_t N>
std::vector<std::string_view> names(const std::array<NamedModel<Model>, N>& table) {
  std::vector<std::string_view> out;
  out.reserve(N);
  for (const auto& row : table) out.push_back(row.name);
  return out;
}

template <typename Model, std::size_t N>
const NamedModel<Model>& find_model(const std::array<NamedModel<Model>, N>& table, std::string_view key,
                                    const std::string& name) {
  const auto row = std::find_if(table.begin(), table.end(), [&](const auto& r) { return r.name == name; });
  if (row == table.end())
    throw ConfigError(fmt::format("labeler parameter {}: unknown model {} (known: {})", key, quote_for_message(name),
                                  fmt::join(names(table), ", ")));
  return *row;
}

}  // namespace

LaneModels make_lane_models(const LaneAssignmentParams& params) {
  return {find_model(kEmissionModels, "lanes.emission_model", params.emission_model).make(params),
          find_model(kTransitionModels, "lanes.transition_model", params.transition_model).make(params)};
}

void require_known_lane_models(const LaneAssignmentParams& params) {
  find_model(kEmissionModels, "lanes.emission_model", params.emission_model);
  find_model(kTransitionModels, "lanes.transition_model", params.transition_model);
}

std::vector<std::string_view> emission_model_names() { return names(kEmissionModels); }
std::vector<std::string_view> transition_model_names() { return names(kTransitionModels); }

}  // namespace actseq::labeler
