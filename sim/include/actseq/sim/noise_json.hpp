// The recording model's parameters (NoiseParams) as JSON, written and read in this one place: run manifests,
// labeler reports and exports all record the noise a recording was made with.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "actseq/sim/noise.hpp"

namespace actseq::sim {

// How much of the driver behaviour (NoiseParams::driver) the JSON holds.
enum class DriverInNoiseJson {
  parameters,    // "driver_behaviour": {"enabled": true, "wander_amplitude_m": [min, max], ...} ({"enabled": false}
                 // when off): a run's manifest
  enabled_only,  // "driver_behaviour": true / false: the labeler check's levels
  left_out,      // no "driver_behaviour": an export (its drivers are the scenario's)
};

// {"position_sigma_m", "bias_sigma_m", "bias_time_constant_s", "drop_probability"} and the driver behaviour as asked,
// in that order.
nlohmann::ordered_json to_json(const NoiseParams& params, DriverInNoiseJson driver = DriverInNoiseJson::parameters);

// Reads any of to_json's layouts (driver_behaviour as an object or true / false). Missing keys keep their defaults;
// unknown keys, wrong types and values validate() refuses are ConfigErrors naming `source` and the key.
NoiseParams noise_params_from_json(const nlohmann::json& json, const std::string& source = "noise");

}  // namespace actseq::sim
