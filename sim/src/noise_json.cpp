#include "actseq/sim/noise_json.hpp"

#include <fmt/format.h>

#include <array>
#include <nlohmann/json.hpp>
#include <string_view>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"

namespace actseq::sim {

namespace {

using nlohmann::json;
using nlohmann::ordered_json;  // keys in the order of the tables below (a run's manifest keeps them)

struct NoiseField {
  std::string_view key;
  double NoiseParams::*member;
};
constexpr std::array<NoiseField, 4> noise_fields{{
    {"position_sigma_m", &NoiseParams::position_sigma_m},
    {"bias_sigma_m", &NoiseParams::bias_sigma_m},
    {"bias_time_constant_s", &NoiseParams::bias_time_constant_s},
    {"drop_probability", &NoiseParams::drop_probability},
}};

// The driver behaviour's drawn ranges, one [min, max] pair under one key; then its single values.
struct DriverRange {
  std::string_view key;
  double DriverBehaviourParams::*min;
  double DriverBehaviourParams::*max;
};
constexpr std::array<DriverRange, 3> driver_ranges{{
    {"wander_amplitude_m", &DriverBehaviourParams::wander_amplitude_min_m,
     &DriverBehaviourParams::wander_amplitude_max_m},
    {"wander_wavelength_m", &DriverBehaviourParams::wander_wavelength_min_m,
     &DriverBehaviourParams::wander_wavelength_max_m},
    {"corner_cut_fraction", &DriverBehaviourParams::corner_cut_fraction_min,
     &DriverBehaviourParams::corner_cut_fraction_max},
}};
struct DriverValue {
  std::string_view key;
  double DriverBehaviourParams::*member;
};
constexpr std::array<DriverValue, 5> driver_values{{
    {"corner_cut_max_m", &DriverBehaviourParams::corner_cut_max_m},
    {"cut_start_probability", &DriverBehaviourParams::cut_start_probability},
    {"cut_end_probability", &DriverBehaviourParams::cut_end_probability},
    {"min_recorded_s", &DriverBehaviourParams::min_recorded_s},
    {"smoothing_s", &DriverBehaviourParams::smoothing_s},
}};

ordered_json driver_json(const DriverBehaviourParams& p) {
  if (!p.enabled) return {{"enabled", false}};
  ordered_json out = {{"enabled", true}};
  for (const DriverRange& r : driver_ranges) out[std::string(r.key)] = {p.*r.min, p.*r.max};
  for (const DriverValue& v : driver_values) out[std::string(v.key)] = p.*v.member;
  return out;
}

class NoiseReader {
 public:
  explicit NoiseReader(const std::string& source) : source_(source) {}

  NoiseParams read(const json& noise) const {
    if (!noise.is_object()) fail(fmt::format("noise: expected a JSON object, got {}", noise.dump()));
    NoiseParams params;
    for (const auto& [key, value] : noise.items()) {
      if (key == "driver_behaviour") {
        read_driver(value, params.driver);
        continue;
      }
      const auto* field = find(noise_fields, key);
      if (field == nullptr)
        fail(
            fmt::format("noise: unknown key {} (known: position_sigma_m, bias_sigma_m, bias_time_constant_s, "
                        "drop_probability, driver_behaviour)",
                        quote_for_message(key)));
      params.*field->member = number(value, fmt::format("noise.{}", key));
    }
    try {
      params.validate();
    } catch (const ConfigError& e) {
      fail(e.what());
    }
    return params;
  }

 private:
  void read_driver(const json& value, DriverBehaviourParams& driver) const {
    if (value.is_boolean()) {  // DriverInNoiseJson::enabled_only
      driver.enabled = value.get<bool>();
      return;
    }
    if (!value.is_object())
      fail(fmt::format("noise.driver_behaviour: expected true, false or an object, got {}", value.dump()));
    for (const auto& [key, v] : value.items()) {
      const std::string where = fmt::format("noise.driver_behaviour.{}", key);
      if (key == "enabled") {
        if (!v.is_boolean()) fail(fmt::format("{}: expected true or false, got {}", where, v.dump()));
        driver.enabled = v.get<bool>();
      } else if (const auto* range = find(driver_ranges, key)) {
        if (!v.is_array() || v.size() != 2) fail(fmt::format("{}: expected [min, max], got {}", where, v.dump()));
        driver.*range->min = number(v[0], where);
        driver.*range->max = number(v[1], where);
      } else if (const auto* single = find(driver_values, key)) {
        driver.*single->member = number(v, where);
      } else {
        fail(fmt::format("noise.driver_behaviour: unknown key {}", quote_for_message(key)));
      }
    }
  }

  template <typename Row, std::size_t N>
  static const Row* find(const std::array<Row, N>& rows, std::string_view key) {
    for (const Row& row : rows)
      if (row.key == key) return &row;
    return nullptr;
  }

  double number(const json& value, const std::string& where) const {
    if (!value.is_number()) fail(fmt::format("{}: expected a number, got {}", where, value.dump()));
    return value.get<double>();
  }

  [[noreturn]] void fail(const std::string& what) const { throw ConfigError(fmt::format("{}: {}", source_, what)); }

  std::string source_;
};

}  // namespace

ordered_json to_json(const NoiseParams& params, DriverInNoiseJson driver) {
  ordered_json out = ordered_json::object();
  for (const NoiseField& f : noise_fields) out[std::string(f.key)] = params.*f.member;
  switch (driver) {
    case DriverInNoiseJson::parameters:
      out["driver_behaviour"] = driver_json(params.driver);
      break;
    case DriverInNoiseJson::enabled_only:
      out["driver_behaviour"] = params.driver.enabled;
      break;
    case DriverInNoiseJson::left_out:
      break;
  }
  return out;
}

NoiseParams noise_params_from_json(const json& json, const std::string& source) {
  return NoiseReader(source).read(json);
}

}  // namespace actseq::sim
