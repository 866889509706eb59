// Labeler parameters: the paper's defaults, validation naming the key, JSON config files and --set overrides.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/labeler/params.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::labeler {
namespace {

TEST(LabelerParams, DefaultsAreThePapersAndValid) {
  const LabelerParams p;
  EXPECT_NO_THROW(p.validate());
  EXPECT_EQ(p.lanes.candidate_radius_m, 5.0);
  EXPECT_EQ(p.lanes.successor_weight, 1.0);
  EXPECT_EQ(p.lanes.predecessor_weight, 0.5);
  EXPECT_EQ(p.lanes.neighbour_weight, 0.3);
  EXPECT_EQ(p.lanes.unconnected_weight, 0.001);
}

TEST(LabelerParams, ValidationNamesTheBadKey) {
  LabelerParams p;
  p.lanes.neighbour_weight = 1.5;
  EXPECT_NE(test::config_error([&] { p.validate(); }).find("lanes.neighbour_weight"), std::string::npos);
  p = {};
  p.smoother.measurement_sigma_m = -1;
  EXPECT_NE(test::config_error([&] { p.validate(); }).find("smoother.measurement_sigma_m"), std::string::npos);
  p = {};
  p.actions.lane_change_max_duration_s = 0.5;
  EXPECT_NE(test::config_error([&] { p.validate(); }).find("actions.lane_change_max_duration_s"), std::string::npos);
  p = {};
  p.actions.yaw_lag_half_length_m = -0.5;
  EXPECT_NE(test::config_error([&] { p.validate(); }).find("actions.yaw_lag_half_length_m"), std::string::npos);
  for (const double gap_s : {0.0, -1.0, 1e9, std::nan("")}) {  // positive, at most a day
    p = {};
    p.track.max_gap_s = gap_s;
    EXPECT_NE(test::config_error([&] { p.validate(); }).find("track.max_gap_s"), std::string::npos) << gap_s;
  }
  p = {};
  p.track.max_gap_s = 86400;
  EXPECT_NO_THROW(p.validate());
}

TEST(LabelerParams, JsonRoundTripKeepsEveryValue) {
  LabelerParams p;
  p.lanes.use_heading = false;
  p.actions.lane_change_profile = LateralProfile::cosine;
  p.smoother.jerk_psd_m2ps5 = 1.25;
  p.lanes.max_off_map_steps = 4;
  p.track.label_on_map_part = true;
  const LabelerParams back = labeler_params_from_json(to_json(p));
  EXPECT_EQ(to_json(back), to_json(p));
  EXPECT_FALSE(back.lanes.use_heading);
  EXPECT_TRUE(back.track.label_on_map_part);
  EXPECT_EQ(back.actions.lane_change_profile, LateralProfile::cosine);
}

TEST(LabelerParams, ConfigFileKeepsDefaultsForMissingKeysAndRejectsUnknownOnes) {
  const test::ScratchDir dir("labeler_params");
  const auto path = dir / "params.json";
  write_file_atomically(path, R"({"lanes": {"neighbour_weight": 0.2}})");
  const LabelerParams p = load_labeler_params(path);
  EXPECT_EQ(p.lanes.neighbour_weight, 0.2);
  EXPECT_EQ(p.lanes.predecessor_weight, 0.5);

  write_file_atomically(path, R"({"lanes": {"neighbor_weight": 0.2}})");
  EXPECT_NE(test::config_error([&] { load_labeler_params(path); }).find("lanes.neighbor_weight"), std::string::npos);
  write_file_atomically(path, R"({"lanes": {"use_heading": "yes"}})");
  EXPECT_NE(test::config_error([&] { load_labeler_params(path); }).find("expected true or false"), std::string::npos);
  write_file_atomically(path, R"({"lanes": )");
  EXPECT_THROW(load_labeler_params(path), InputError);
}

TEST(LabelerParams, SetOverridesOneKeyAndValidates) {
  LabelerParams p;
  apply_param_override(p, "lanes.use_heading=false");
  apply_param_override(p, "actions.lane_change_profile=cosine");
  apply_param_override(p, "smoother.measurement_sigma_m=0.5");
  EXPECT_FALSE(p.lanes.use_heading);
  EXPECT_EQ(p.actions.lane_change_profile, LateralProfile::cosine);
  EXPECT_EQ(p.smoother.measurement_sigma_m, 0.5);
  EXPECT_NE(
      test::config_error([&] { apply_param_override(p, "lanes.alpha=0.1"); }).find("unknown parameter lanes.alpha"),
      std::string::npos);
  EXPECT_NE(
      test::config_error([&] { apply_param_override(p, "lanes.unconnected_weight=0"); }).find("unconnected_weight"),
      std::string::npos);
  EXPECT_NE(test::config_error([&] { apply_param_override(p, "use_heading"); }).find("section.key=value"),
            std::string::npos);
  EXPECT_EQ(p.lanes.unconnected_weight, 0.001);  // a rejected override leaves the parameters as they were
}

}  // namespace
}  // namespace actseq::labeler
