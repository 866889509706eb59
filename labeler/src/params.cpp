#include "actseq/labeler/params.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"
#include "actseq/core/strict_json.hpp"
#include "actseq/labeler/lane_models.hpp"

namespace actseq::labeler {

std::string_view to_string(LateralProfile profile) {
  switch (profile) {
    case LateralProfile::constant_rate:
      return "constant_rate";
    case LateralProfile::cosine:
      return "cosine";
  }
  return "?";
}

namespace {

// Visits every parameter as (section, key, field): one list drives JSON output, input and --set overrides.
template <typename Params, typename Visitor>
void visit_fields(Params& p, Visitor&& visit) {
  visit("smoother", "measurement_sigma_m", p.smoother.measurement_sigma_m);
  visit("smoother", "jerk_psd_m2ps5", p.smoother.jerk_psd_m2ps5);
  visit("smoother", "initial_velocity_sigma_mps", p.smoother.initial_velocity_sigma_mps);
  visit("smoother", "initial_acceleration_sigma_mps2", p.smoother.initial_acceleration_sigma_mps2);
  visit("lanes", "candidate_radius_m", p.lanes.candidate_radius_m);
  visit("lanes", "stay_weight", p.lanes.stay_weight);
  visit("lanes", "successor_weight", p.lanes.successor_weight);
  visit("lanes", "predecessor_weight", p.lanes.predecessor_weight);
  visit("lanes", "neighbour_weight", p.lanes.neighbour_weight);
  visit("lanes", "unconnected_weight", p.lanes.unconnected_weight);
  visit("lanes", "allow_two_hops", p.lanes.allow_two_hops);
  visit("lanes", "two_hop_slack_m", p.lanes.two_hop_slack_m);
  visit("lanes", "lateral_sigma_m", p.lanes.lateral_sigma_m);
  visit("lanes", "use_heading", p.lanes.use_heading);
  visit("lanes", "heading_kappa", p.lanes.heading_kappa);
  visit("lanes", "heading_min_speed_mps", p.lanes.heading_min_speed_mps);
  visit("lanes", "heading_full_speed_mps", p.lanes.heading_full_speed_mps);
  visit("lanes", "lookahead_m", p.lanes.lookahead_m);
  visit("lanes", "lookahead_max_time_s", p.lanes.lookahead_max_time_s);
  visit("lanes", "max_off_map_steps", p.lanes.max_off_map_steps);
  visit("lanes", "connected_fallback", p.lanes.connected_fallback);
  visit("lanes", "connected_max_outside_m", p.lanes.connected_max_outside_m);
  visit("lanes", "connected_max_outside_s", p.lanes.connected_max_outside_s);
  visit("lanes", "wrong_way_min_s", p.lanes.wrong_way_min_s);
  visit("lanes", "standing_speed_mps", p.lanes.standing_speed_mps);
  visit("lanes", "emission_model", p.lanes.emission_model);
  visit("lanes", "transition_model", p.lanes.transition_model);
  visit("actions", "lane_change_profile", p.actions.lane_change_profile);
  visit("actions", "lane_change_min_duration_s", p.actions.lane_change_min_duration_s);
  visit("actions", "lane_change_max_duration_s", p.actions.lane_change_max_duration_s);
  visit("actions", "lane_level_sigma_m", p.actions.lane_level_sigma_m);
  visit("actions", "yaw_lag_half_length_m", p.actions.yaw_lag_half_length_m);
  visit("actions", "fit_coarse_step_s", p.actions.fit_coarse_step_s);
  visit("actions", "fit_fine_step_s", p.actions.fit_fine_step_s);
  visit("actions", "partial_min_gain_nats", p.actions.partial_min_gain_nats);
  visit("actions", "min_lateral_speed_mps", p.actions.min_lateral_speed_mps);
  visit("actions", "partial_min_offset_m", p.actions.partial_min_offset_m);
  visit("actions", "partial_min_share", p.actions.partial_min_share);
  visit("actions", "partial_bend_min_deg", p.actions.partial_bend_min_deg);
  visit("actions", "partial_bend_min_share", p.actions.partial_bend_min_share);
  visit("actions", "turn_min_heading_deg", p.actions.turn_min_heading_deg);
  visit("actions", "turn_min_run_m", p.actions.turn_min_run_m);
  visit("actions", "turn_short_run_min_share", p.actions.turn_short_run_min_share);
  visit("actions", "turn_short_run_declared_turns", p.actions.turn_short_run_declared_turns);
  visit("track", "min_samples", p.track.min_samples);
  visit("track", "min_duration_s", p.track.min_duration_s);
  visit("track", "max_gap_s", p.track.max_gap_s);
  visit("track", "label_on_map_part", p.track.label_on_map_part);
}

void require(bool ok, std::string_view key, const std::string& what) {
  if (!ok) throw ConfigError(fmt::format("labeler parameter {}: {}", key, what));
}
void require_positive(double value, std::string_view key) {
  require(std::isfinite(value) && value > 0, key, fmt::format("must be a positive number, got {}", value));
}
void require_non_negative(double value, std::string_view key) {
  require(std::isfinite(value) && value >= 0, key, fmt::format("must be a finite number >= 0, got {}", value));
}
// Upper limits: a value past them is a typo (1e308) that would hang or overflow the labeler, not a setting.
void require_at_most(double value, double limit, std::string_view key) {
  require(value <= limit, key, fmt::format("must be at most {}, got {}", limit, value));
}
void require_weight(double value, std::string_view key) {
  require(std::isfinite(value) && value > 0 && value <= 1, key,
          fmt::format("must be a transition weight in (0, 1], got {}", value));
}

// Reads one field from JSON; wrong types are ConfigErrors naming section.key.
void read_field(const nlohmann::json& value, const std::string& key, double& field) {
  if (!value.is_number())
    throw ConfigError(fmt::format("labeler parameter {}: expected a number, got {}", key, value.dump()));
  field = value.get<double>();
}
void read_field(const nlohmann::json& value, const std::string& key, int& field) {
  if (!value.is_number_integer())
    throw ConfigError(fmt::format("labeler parameter {}: expected an integer, got {}", key, value.dump()));
  constexpr auto int_max = std::numeric_limits<int>::max();
  constexpr auto int_min = std::numeric_limits<int>::min();
  const bool fits = value.is_number_unsigned()
                        ? value.get<std::uint64_t>() <= static_cast<std::uint64_t>(int_max)
                        : value.get<std::int64_t>() >= int_min && value.get<std::int64_t>() <= int_max;  // no wrap
  if (!fits) throw ConfigError(fmt::format("labeler parameter {}: {} is out of the integer range", key, value.dump()));
  field = static_cast<int>(value.get<std::int64_t>());
}
void read_field(const nlohmann::json& value, const std::string& key, bool& field) {
  if (!value.is_boolean())
    throw ConfigError(fmt::format("labeler parameter {}: expected true or false, got {}", key, value.dump()));
  field = value.get<bool>();
}
void read_field(const nlohmann::json& value, const std::string& key, LateralProfile& field) {
  for (LateralProfile p : {LateralProfile::constant_rate, LateralProfile::cosine}) {
    if (value.is_string() && value.get<std::string>() == to_string(p)) {
      field = p;
      return;
    }
  }
  throw ConfigError(
      fmt::format("labeler parameter {}: expected \"constant_rate\" or \"cosine\", got {}", key, value.dump()));
}

void read_field(const nlohmann::json& value, const std::string& key, std::string& field) {
  if (!value.is_string())
    throw ConfigError(fmt::format("labeler parameter {}: expected a model name (a string), got {}", key, value.dump()));
  field = value.get<std::string>();
}

nlohmann::json field_json(double v) { return v; }
nlohmann::json field_json(int v) { return v; }
nlohmann::json field_json(bool v) { return v; }
nlohmann::json field_json(LateralProfile v) { return std::string(to_string(v)); }
nlohmann::json field_json(const std::string& v) { return v; }

// Every field, the model names included: what input and --set overrides know.
nlohmann::json all_fields_json(const LabelerParams& params) {
  nlohmann::json out = nlohmann::json::object();
  visit_fields(params,
               [&](const char* section, const char* key, const auto& field) { out[section][key] = field_json(field); });
  return out;
}

}  // namespace

void SmootherParams::validate() const {
  require_positive(measurement_sigma_m, "smoother.measurement_sigma_m");
  require_positive(jerk_psd_m2ps5, "smoother.jerk_psd_m2ps5");
  require_positive(initial_velocity_sigma_mps, "smoother.initial_velocity_sigma_mps");
  require_positive(initial_acceleration_sigma_mps2, "smoother.initial_acceleration_sigma_mps2");
  require_at_most(measurement_sigma_m, 100, "smoother.measurement_sigma_m");
  require_at_most(jerk_psd_m2ps5, 1e4, "smoother.jerk_psd_m2ps5");
  require_at_most(initial_velocity_sigma_mps, 1000, "smoother.initial_velocity_sigma_mps");
  require_at_most(initial_acceleration_sigma_mps2, 1000, "smoother.initial_acceleration_sigma_mps2");
}

void LaneAssignmentParams::validate() const {
  require_positive(candidate_radius_m, "lanes.candidate_radius_m");
  require_weight(stay_weight, "lanes.stay_weight");
  require_weight(successor_weight, "lanes.successor_weight");
  require_weight(predecessor_weight, "lanes.predecessor_weight");
  require_weight(neighbour_weight, "lanes.neighbour_weight");
  require_weight(unconnected_weight, "lanes.unconnected_weight");
  require_non_negative(two_hop_slack_m, "lanes.two_hop_slack_m");
  require_positive(lateral_sigma_m, "lanes.lateral_sigma_m");
  require_non_negative(heading_kappa, "lanes.heading_kappa");
  require_non_negative(heading_min_speed_mps, "lanes.heading_min_speed_mps");
  require(std::isfinite(heading_full_speed_mps) && heading_full_speed_mps > heading_min_speed_mps,
          "lanes.heading_full_speed_mps", "must be greater than lanes.heading_min_speed_mps");
  require_non_negative(lookahead_m, "lanes.lookahead_m");
  require_non_negative(lookahead_max_time_s, "lanes.lookahead_max_time_s");
  require(max_off_map_steps >= 0, "lanes.max_off_map_steps", fmt::format("must be >= 0, got {}", max_off_map_steps));
  require_at_most(candidate_radius_m, 100, "lanes.candidate_radius_m");  // the paper's 5 m; 100 m is a whole junction
  require_at_most(two_hop_slack_m, 100, "lanes.two_hop_slack_m");
  require_at_most(lateral_sigma_m, 100, "lanes.lateral_sigma_m");
  require_at_most(heading_kappa, 1000, "lanes.heading_kappa");
  require_at_most(heading_full_speed_mps, 100, "lanes.heading_full_speed_mps");
  require_at_most(lookahead_m, 1000, "lanes.lookahead_m");
  require_at_most(lookahead_max_time_s, 60, "lanes.lookahead_max_time_s");
  require_at_most(max_off_map_steps, 100000, "lanes.max_off_map_steps");
  require_non_negative(connected_max_outside_m, "lanes.connected_max_outside_m");
  require_non_negative(connected_max_outside_s, "lanes.connected_max_outside_s");
  require_non_negative(wrong_way_min_s, "lanes.wrong_way_min_s");
  require_at_most(connected_max_outside_m, 100, "lanes.connected_max_outside_m");
  require_at_most(connected_max_outside_s, 3600, "lanes.connected_max_outside_s");
  require_at_most(wrong_way_min_s, 3600, "lanes.wrong_way_min_s");
  require_known_lane_models(*this);
  require_non_negative(standing_speed_mps, "lanes.standing_speed_mps");
  require_at_most(standing_speed_mps, 100, "lanes.standing_speed_mps");
}

void ActionParams::validate() const {
  require_positive(lane_change_min_duration_s, "actions.lane_change_min_duration_s");
  require(std::isfinite(lane_change_max_duration_s) && lane_change_max_duration_s > lane_change_min_duration_s,
          "actions.lane_change_max_duration_s", "must be greater than actions.lane_change_min_duration_s");
  require(lane_change_max_duration_s <= 60, "actions.lane_change_max_duration_s", "must be at most 60 s");
  require_positive(lane_level_sigma_m, "actions.lane_level_sigma_m");
  require_non_negative(yaw_lag_half_length_m, "actions.yaw_lag_half_length_m");
  require_positive(fit_coarse_step_s, "actions.fit_coarse_step_s");
  require_positive(fit_fine_step_s, "actions.fit_fine_step_s");
  require(fit_fine_step_s <= fit_coarse_step_s, "actions.fit_fine_step_s", "must not exceed actions.fit_coarse_step_s");
  require(lane_change_max_duration_s / fit_coarse_step_s <= 2000, "actions.fit_coarse_step_s",
          "too fine for actions.lane_change_max_duration_s (more than 2000 grid steps)");
  require_non_negative(partial_min_gain_nats, "actions.partial_min_gain_nats");
  require_non_negative(min_lateral_speed_mps, "actions.min_lateral_speed_mps");
  require_non_negative(partial_min_offset_m, "actions.partial_min_offset_m");
  require(std::isfinite(partial_min_share) && partial_min_share >= 0 && partial_min_share <= 1,
          "actions.partial_min_share", fmt::format("must be a share in [0, 1], got {}", partial_min_share));
  require(std::isfinite(partial_bend_min_deg) && partial_bend_min_deg >= 0 && partial_bend_min_deg <= 180,
          "actions.partial_bend_min_deg", fmt::format("must be an angle in [0, 180], got {}", partial_bend_min_deg));
  require(std::isfinite(partial_bend_min_share) && partial_bend_min_share >= 0 && partial_bend_min_share <= 1,
          "actions.partial_bend_min_share", fmt::format("must be a share in [0, 1], got {}", partial_bend_min_share));
  require(std::isfinite(turn_min_heading_deg) && turn_min_heading_deg >= 0 && turn_min_heading_deg <= 180,
          "actions.turn_min_heading_deg", fmt::format("must be an angle in [0, 180], got {}", turn_min_heading_deg));
  require_non_negative(turn_min_run_m, "actions.turn_min_run_m");
  require_at_most(turn_min_run_m, 1000, "actions.turn_min_run_m");
  require(std::isfinite(turn_short_run_min_share) && turn_short_run_min_share >= 0 && turn_short_run_min_share <= 1,
          "actions.turn_short_run_min_share",
          fmt::format("must be a share in [0, 1], got {}", turn_short_run_min_share));
  require_at_most(lane_level_sigma_m, 100, "actions.lane_level_sigma_m");
  require_at_most(yaw_lag_half_length_m, 100, "actions.yaw_lag_half_length_m");
  require_at_most(fit_coarse_step_s, 10, "actions.fit_coarse_step_s");
  require_at_most(partial_min_gain_nats, 1e6, "actions.partial_min_gain_nats");
  require_at_most(min_lateral_speed_mps, 100, "actions.min_lateral_speed_mps");
  require_at_most(partial_min_offset_m, 100, "actions.partial_min_offset_m");
}

void TrackParams::validate() const {
  require(min_samples >= 2, "track.min_samples", fmt::format("must be >= 2, got {}", min_samples));
  require_non_negative(min_duration_s, "track.min_duration_s");
  require_at_most(min_samples, 1000000, "track.min_samples");
  require_at_most(min_duration_s, 86400, "track.min_duration_s");
  require_positive(max_gap_s, "track.max_gap_s");
  require_at_most(max_gap_s, 86400, "track.max_gap_s");
}

void LabelerParams::validate() const {
  smoother.validate();
  lanes.validate();
  actions.validate();
  track.validate();
}

nlohmann::json to_json(const LabelerParams& params) {
  nlohmann::json out = all_fields_json(params);
  const LaneAssignmentParams defaults;
  if (params.lanes.emission_model == defaults.emission_model) out["lanes"].erase("emission_model");
  if (params.lanes.transition_model == defaults.transition_model) out["lanes"].erase("transition_model");
  return out;
}

LabelerParams labeler_params_from_json(const nlohmann::json& json, const std::string& source) {
  const auto fail = [&](const std::string& what) { throw ConfigError(fmt::format("{}: {}", source, what)); };
  if (!json.is_object()) fail("expected a JSON object with sections smoother, lanes, actions, track");
  LabelerParams params;
  const nlohmann::json defaults = all_fields_json(params);
  for (const auto& [section, body] : json.items()) {
    if (!defaults.contains(section))
      fail(fmt::format("unknown section '{}' (known: smoother, lanes, actions, track)", section));
    if (!body.is_object()) fail(fmt::format("section '{}' must be an object", section));
    for (const auto& [key, value] : body.items())
      if (!defaults[section].contains(key)) fail(fmt::format("unknown parameter {}.{}", section, key));
  }
  try {
    visit_fields(params, [&](const char* section, const char* key, auto& field) {
      if (json.contains(section) && json[section].contains(key))
        read_field(json[section][key], fmt::format("{}.{}", section, key), field);
    });
    params.validate();
  } catch (const ConfigError& e) {
    fail(e.what());
  }
  return params;
}

LabelerParams load_labeler_params(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  nlohmann::json json;
  try {
    json = parse_json_strict(text, path.string());  // a key given twice is an error, not "the last wins"
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path.string(), std::nullopt, fmt::format("not valid JSON: {}", e.what()));
  }
  return labeler_params_from_json(json, path.string());
}

void apply_param_override(LabelerParams& params, std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  const std::size_t dot = assignment.find('.');
  if (eq == std::string_view::npos || dot == std::string_view::npos || dot > eq)
    throw ConfigError(fmt::format("--set {}: expected section.key=value, e.g. lanes.use_heading=false",
                                  quote_for_message(assignment)));
  const std::string section(assignment.substr(0, dot));
  const std::string key(assignment.substr(dot + 1, eq - dot - 1));
  const std::string text(assignment.substr(eq + 1));
  nlohmann::json value = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) value = text;  // bare word: a string such as cosine
  nlohmann::json json = all_fields_json(params);
  if (!json.contains(section) || !json[section].contains(key))
    throw ConfigError(fmt::format("--set {}: unknown parameter {}.{} (actseq label --print-config lists them)",
                                  quote_for_message(assignment), section.substr(0, 40), key.substr(0, 40)));
  json[section][key] = value;
  params = labeler_params_from_json(json, fmt::format("--set {}", quote_for_message(assignment)));
}

}  // namespace actseq::labeler
