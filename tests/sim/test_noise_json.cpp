// NoiseParams as JSON: what a run's manifest, the labeler check and an export record, read back; bad values named.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/sim/noise_json.hpp"

namespace actseq::sim {
namespace {

std::string config_error(const nlohmann::json& json) {
  try {
    noise_params_from_json(json, "manifest.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no ConfigError)";
}

NoiseParams changed_noise() {
  NoiseParams p;
  p.position_sigma_m = 0.5;
  p.bias_sigma_m = 0.1;
  p.bias_time_constant_s = 4;
  p.drop_probability = 0.05;
  p.driver.wander_amplitude_min_m = 0.1;
  p.driver.wander_amplitude_max_m = 0.3;
  p.driver.corner_cut_max_m = 1.0;
  p.driver.smoothing_s = 0.5;
  return p;
}

TEST(NoiseJson, ARunManifestsNoiseReadsBackAsTheSameParameters) {
  const NoiseParams p = changed_noise();
  const nlohmann::ordered_json written = to_json(p);
  // The manifest's layout, in its order: the four detector values, then the driver behaviour with its ranges.
  EXPECT_EQ(written.dump(),
            R"({"position_sigma_m":0.5,"bias_sigma_m":0.1,"bias_time_constant_s":4.0,"drop_probability":0.05,)"
            R"("driver_behaviour":{"enabled":true,"wander_amplitude_m":[0.1,0.3],"wander_wavelength_m":[80.0,250.0],)"
            R"("corner_cut_fraction":[0.1,0.4],"corner_cut_max_m":1.0,"cut_start_probability":0.3,)"
            R"("cut_end_probability":0.3,"min_recorded_s":2.0,"smoothing_s":0.5}})");
  const NoiseParams back = noise_params_from_json(nlohmann::json(written));
  EXPECT_EQ(back.position_sigma_m, 0.5);
  EXPECT_EQ(back.bias_sigma_m, 0.1);
  EXPECT_EQ(back.bias_time_constant_s, 4);
  EXPECT_EQ(back.drop_probability, 0.05);
  EXPECT_TRUE(back.driver.enabled);
  EXPECT_EQ(back.driver.wander_amplitude_min_m, 0.1);
  EXPECT_EQ(back.driver.wander_amplitude_max_m, 0.3);
  EXPECT_EQ(back.driver.corner_cut_max_m, 1.0);
  EXPECT_EQ(back.driver.smoothing_s, 0.5);
  EXPECT_EQ(to_json(back), written);
}

TEST(NoiseJson, TheLabelerChecksAndTheExportsLayoutsReadBackToo) {
  NoiseParams p = changed_noise();
  p.driver.enabled = false;
  EXPECT_EQ(to_json(p).at("driver_behaviour").dump(), R"({"enabled":false})");
  const nlohmann::ordered_json check = to_json(p, DriverInNoiseJson::enabled_only);
  EXPECT_EQ(check.at("driver_behaviour"), false);
  EXPECT_FALSE(noise_params_from_json(nlohmann::json(check)).driver.enabled);
  const nlohmann::ordered_json exported = to_json(p, DriverInNoiseJson::left_out);
  EXPECT_FALSE(exported.contains("driver_behaviour"));
  const NoiseParams back = noise_params_from_json(nlohmann::json(exported));
  EXPECT_EQ(back.position_sigma_m, 0.5);
  EXPECT_TRUE(back.driver.enabled);  // not recorded: the default
  EXPECT_EQ(noise_params_from_json(nlohmann::json::object()).position_sigma_m, NoiseParams{}.position_sigma_m);
}

TEST(NoiseJson, AMalformedValueIsAConfigErrorNamingTheKey) {
  EXPECT_EQ(config_error({{"position_sigma_m", "0.3"}}),
            R"(manifest.json: noise.position_sigma_m: expected a number, got "0.3")");
  EXPECT_EQ(config_error({{"drop_probability", 1.5}}),
            "manifest.json: noise drop probability must be in [0, 1), got 1.5");
  EXPECT_EQ(config_error({{"position_sigma", 0.3}}),
            "manifest.json: noise: unknown key 'position_sigma' (known: position_sigma_m, bias_sigma_m, "
            "bias_time_constant_s, drop_probability, driver_behaviour)");
  EXPECT_EQ(config_error({{"driver_behaviour", {{"wander_amplitude_m", 0.3}}}}),
            "manifest.json: noise.driver_behaviour.wander_amplitude_m: expected [min, max], got 0.3");
  EXPECT_EQ(config_error({{"driver_behaviour", {{"enabled", 1}}}}),
            "manifest.json: noise.driver_behaviour.enabled: expected true or false, got 1");
  EXPECT_EQ(config_error({{"driver_behaviour", {{"smoothing_s", 20.0}}}}),
            "manifest.json: driver behaviour smoothing_s must be in [0, 10] s, got 20");
  EXPECT_EQ(config_error(nlohmann::json::array()), "manifest.json: noise: expected a JSON object, got []");
}

}  // namespace
}  // namespace actseq::sim
