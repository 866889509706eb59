// The labeler's HMM models chosen by name from LabelerParams (make_lane_models): the choice decides the labels of
// label_track, an unknown name is a ConfigError naming it, and the default names stay out of the JSON.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/labeler/lane_models.hpp"
#include "actseq/test/map_builders.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::labeler {
namespace {

using data::Action;

// The lanes a track's steps are on, each run of steps once.
std::vector<std::string> lane_runs(const map::LaneGraph& g, const TrackLabels& labels) {
  std::vector<std::string> out;
  for (const LabeledStep& s : labels.steps)
    if (out.empty() || out.back() != g.lane(*s.lane).external_id) out.push_back(g.lane(*s.lane).external_id);
  return out;
}

// A car on the middle lane of test::three_lane_corridor drifts 2 m to the left, 0.25 m over the lane line, in 1 s,
// stays there 0.7 s and drifts back in 1 s.
//
//   y=7.0   a2 ===============> b2 ===============>
//   y=5.5                 .-----.                     <- the drift
//   y=3.5   a1 ==========' b1 ===`================>   <- the car's lane
//   y=0.0   a0 ===============> b0 ===============>
test::DriveSpec drift_over_the_left_lane_line() {
  test::DriveSpec spec{{"a1", "b1"}, 40, 10, 8};
  spec.lateral.offset_m = [](double t_s) {
    const double out = std::clamp(t_s - 2.0, 0.0, 1.0);
    const double back = std::clamp(t_s - 3.7, 0.0, 1.0);
    return 2.0 * (out - back);
  };
  spec.lateral.yaw_rad = [](double, double) { return 0.0; };
  return spec;
}

TEST(LaneModels, TheEmissionModelTheParamsNameDecidesTheLanes) {
  const auto g = test::three_lane_corridor();
  const auto track = test::drive(g, drift_over_the_left_lane_line());
  LabelerParams params;
  // The default Gaussian: 0.25 m over the line for 0.7 s is enough to put the car on the left lane and back.
  const TrackLabels gaussian = label_track(g, track, params);
  ASSERT_TRUE(gaussian.labelable) << gaussian.reason_detail;
  EXPECT_EQ(lane_runs(g, gaussian), (std::vector<std::string>{"a1", "a2", "a1", "b1"}));
  EXPECT_EQ(gaussian.ordered,
            (std::vector<Action>{Action::cruise, Action::change_left, Action::change_right, Action::cruise}));
  // The Laplace emission's lighter penalty far from a centre keeps the car in its lane: no lane changes.
  params.lanes.emission_model = "laplace_lateral_heading";
  ASSERT_NO_THROW(params.validate());
  const TrackLabels laplace = label_track(g, track, params);
  ASSERT_TRUE(laplace.labelable) << laplace.reason_detail;
  EXPECT_EQ(lane_runs(g, laplace), (std::vector<std::string>{"a1", "b1"}));
  EXPECT_EQ(laplace.ordered, std::vector<Action>{Action::cruise});
  // Chosen from a config file's JSON or a --set override as well.
  LabelerParams from_set;
  apply_param_override(from_set, "lanes.emission_model=laplace_lateral_heading");
  EXPECT_EQ(label_track(g, track, from_set).ordered, laplace.ordered);
}

TEST(LaneModels, AnUnknownModelNameIsAConfigErrorNamingIt) {
  LabelerParams params;
  params.lanes.emission_model = "kalman_lateral";
  const std::string expected =
      "labeler parameter lanes.emission_model: unknown model 'kalman_lateral' (known: lateral_heading, "
      "laplace_lateral_heading)";
  EXPECT_EQ(test::config_error([&] { params.validate(); }), expected);
  EXPECT_EQ(test::config_error([&] { make_lane_models(params.lanes); }), expected);
  params = {};
  params.lanes.transition_model = "uniform";
  EXPECT_EQ(test::config_error([&] { params.validate(); }),
            "labeler parameter lanes.transition_model: unknown model 'uniform' (known: graph)");
  EXPECT_EQ(test::config_error(
                [] { labeler_params_from_json(nlohmann::json::parse(R"({"lanes": {"emission_model": 3}})")); }),
            "labeler config: labeler parameter lanes.emission_model: expected a model name (a string), got 3");
  EXPECT_EQ(test::config_error([] {
              labeler_params_from_json(nlohmann::json::parse(R"({"lanes": {"transition_model": "x"}})"), "my.json");
            }),
            "my.json: labeler parameter lanes.transition_model: unknown model 'x' (known: graph)");
}

TEST(LaneModels, TheDefaultNamesStayOutOfTheJsonAnotherIsRecorded) {
  LabelerParams params;
  EXPECT_EQ(emission_model_names().front(), params.lanes.emission_model);
  EXPECT_EQ(transition_model_names().front(), params.lanes.transition_model);
  EXPECT_FALSE(to_json(params)["lanes"].contains("emission_model"));  // a dataset's manifest keeps its bytes
  EXPECT_FALSE(to_json(params)["lanes"].contains("transition_model"));
  params.lanes.emission_model = "laplace_lateral_heading";
  const nlohmann::json json = to_json(params);
  EXPECT_EQ(json["lanes"]["emission_model"], "laplace_lateral_heading");
  EXPECT_EQ(labeler_params_from_json(json).lanes.emission_model, "laplace_lateral_heading");
}

}  // namespace
}  // namespace actseq::labeler
