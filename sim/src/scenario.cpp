// Scenario JSON reader: strict about keys and types, errors name the file and the JSON path of the bad field.
#include "actseq/sim/scenario.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/strict_json.hpp"
#include "actseq/sim/simulator.hpp"

namespace actseq::sim {

namespace {

using nlohmann::json;

// SUMO vType attributes a scenario may set. Anything else is rejected here rather than by SUMO mid-run;
// laneChangeModel is absent on purpose: the sublane model (SL2015) would need --lateral-resolution.
const std::set<std::string, std::less<>> allowed_vtype_attributes{"accel",
                                                                  "decel",
                                                                  "emergencyDecel",
                                                                  "apparentDecel",
                                                                  "sigma",
                                                                  "tau",
                                                                  "length",
                                                                  "width",
                                                                  "minGap",
                                                                  "maxSpeed",
                                                                  "speedFactor",
                                                                  "speedDev",
                                                                  "color",
                                                                  "carFollowModel",
                                                                  "actionStepLength",
                                                                  "lcStrategic",
                                                                  "lcCooperative",
                                                                  "lcSpeedGain",
                                                                  "lcKeepRight",
                                                                  "lcOvertakeRight",
                                                                  "lcOpposite",
                                                                  "lcLookaheadLeft",
                                                                  "lcSpeedGainRight",
                                                                  "lcAssertive",
                                                                  "lcImpatience",
                                                                  "lcTimeToImpatience",
                                                                  "lcAccelLat",
                                                                  "lcSigma",
                                                                  "jmCrossingGap",
                                                                  "jmIgnoreFoeProb",
                                                                  "jmDriveAfterRedTime",
                                                                  "jmSigmaMinor",
                                                                  "jmTimegapMinor",
                                                                  "impatience"};
const std::set<std::string, std::less<>> allowed_vclasses{"passenger", "truck",   "bus",      "delivery",
                                                          "coach",     "trailer", "evehicle", "taxi"};
// Options the scenario must not pass to netgenerate / netconvert because actseq sets them.
const std::set<std::string, std::less<>> owned_tool_options{"-o",
                                                            "--output-file",
                                                            "--output",
                                                            "--seed",
                                                            "--proj.rotate",
                                                            "-s",
                                                            "--sumo-net-file",
                                                            "-n",
                                                            "-e",
                                                            "-x",
                                                            "--node-files",
                                                            "--edge-files",
                                                            "--connection-files",
                                                            "--type-files"};

// One JSON object being read: tracks which keys were used so leftovers (typos) can be reported.
class Fields {
 public:
  Fields(const json& object, std::string path, const std::string& source)
      : object_(object), path_(std::move(path)), source_(source) {
    if (!object.is_object()) fail(path_, "must be a JSON object");
  }

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(source_, std::nullopt, fmt::format("{}: {}", where.empty() ? "top level" : where, what));
  }
  std::string at(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }

  const json* get(std::string_view key) {
    used_.insert(std::string(key));
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  const json& require(std::string_view key) {
    const json* value = get(key);
    if (!value) fail(at(key), "is required");
    return *value;
  }

  std::string string(std::string_view key, const json& value) const {
    if (!value.is_string()) fail(at(key), "must be a string");
    return value.get<std::string>();
  }
  std::optional<std::string> optional_string(std::string_view key) {
    const json* v = get(key);
    return v ? std::optional(string(key, *v)) : std::nullopt;
  }
  double number(std::string_view key, const json& value) const {
    if (!value.is_number()) fail(at(key), "must be a number");
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail(at(key), "must be finite");
    return x;
  }
  std::optional<double> optional_number(std::string_view key) {
    const json* v = get(key);
    return v ? std::optional(number(key, *v)) : std::nullopt;
  }
  std::optional<std::uint64_t> optional_unsigned(std::string_view key) {
    const json* v = get(key);
    if (!v) return std::nullopt;
    if (!v->is_number_unsigned()) fail(at(key), "must be a non-negative integer");
    return v->get<std::uint64_t>();
  }
  std::vector<std::string> strings(std::string_view key) {
    const json* v = get(key);
    std::vector<std::string> out;
    if (!v) return out;
    if (!v->is_array()) fail(at(key), "must be an array of strings");
    for (std::size_t i = 0; i < v->size(); ++i) {
      if (!(*v)[i].is_string()) fail(fmt::format("{}[{}]", at(key), i), "must be a string");
      out.push_back((*v)[i].get<std::string>());
    }
    return out;
  }
  // SUMO attribute text: strings as they are, numbers written back without loss, integers as integers.
  std::string attribute_text(std::string_view key, const json& value) const {
    if (value.is_string()) return value.get<std::string>();
    if (value.is_number_integer()) return std::to_string(value.get<long long>());
    if (value.is_number()) return fmt::format("{}", number(key, value));
    fail(at(key), "must be a string or a number");
  }
  // A number, or {"min": a, "max": b}.
  Range range(std::string_view key, const json& value) const {
    if (value.is_number()) {
      const double x = number(key, value);
      return {x, x};
    }
    Fields r(value, at(key), source_);
    const Range out{r.number("min", r.require("min")), r.number("max", r.require("max"))};
    r.finish();
    if (out.min > out.max) fail(at(key), fmt::format("min {} is larger than max {}", out.min, out.max));
    return out;
  }

  void finish() const {
    for (const auto& [key, value] : object_.items())
      if (!used_.contains(key)) fail(at(key), "unknown key (check the spelling; scenarios/README.md lists the keys)");
  }

 private:
  const json& object_;
  std::string path_;
  const std::string& source_;
  std::set<std::string, std::less<>> used_;
};

std::filesystem::path existing_file(Fields& f, std::string_view key, const json& value,
                                    const std::filesystem::path& base_dir) {
  std::filesystem::path path = f.string(key, value);
  if (path.is_relative()) path = base_dir / path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    f.fail(f.at(key), fmt::format("network file {} not found", path.string()));
  return std::filesystem::absolute(path).lexically_normal();
}

void reject_owned_options(Fields& f, std::string_view key, const std::vector<std::string>& options) {
  for (const std::string& option : options) {
    const std::string name = option.substr(0, option.find('='));
    if (owned_tool_options.contains(name))
      f.fail(f.at(key), fmt::format("option {} is set by actseq (use network.rotate_deg / network.seed / the "
                                    "plain file keys instead)",
                                    name));
  }
}

// network.generated: {"family": NAME, KEY: number or {"min", "max"}, ...}; keys the family does not use, ranges
// outside their bounds and fractional counts are refused naming the key's path.
LayoutRecipe parse_layout(Fields& parent, const json& value, const std::string& source) {
  Fields f(value, parent.at("generated"), source);
  const std::string name = f.string("family", f.require("family"));
  const std::optional<LayoutFamily> family = layout_family_from_string(name);
  if (!family) {
    std::vector<std::string> names;
    for (const LayoutFamily known : all_layout_families()) names.emplace_back(to_string(known));
    f.fail(f.at("family"), fmt::format("unknown layout family '{}' (one of {})", name, fmt::join(names, ", ")));
  }
  LayoutRecipe recipe{*family, default_layout_ranges(*family)};
  for (const LayoutKey& key : layout_keys(*family)) {
    const json* v = f.get(key.name);
    if (!v) continue;
    const Range r = f.range(key.name, *v);
    if (r.min < key.lowest || r.max > key.highest)
      f.fail(f.at(key.name),
             fmt::format("[{}, {}] is outside [{}, {}] for family {}", r.min, r.max, key.lowest, key.highest, name));
    if (key.integer && (r.min != std::floor(r.min) || r.max != std::floor(r.max)))
      f.fail(f.at(key.name), fmt::format("[{}, {}]: must be whole numbers", r.min, r.max));
    recipe.ranges.*key.field = r;
  }
  for (const auto& item : value.items()) {
    const std::string& key = item.key();  // a named variable: lambdas cannot capture structured bindings
    if (key == "family") continue;
    const auto& keys = layout_keys(*family);
    if (std::none_of(keys.begin(), keys.end(), [&](const LayoutKey& k) { return k.name == key; })) {
      std::vector<std::string_view> names;
      names.reserve(keys.size());
      for (const LayoutKey& k : keys) names.push_back(k.name);
      f.fail(f.at(key),
             fmt::format("not a key of layout family {} (its keys: family {})", name, fmt::join(names, " ")));
    }
  }
  f.finish();
  return recipe;
}

NetworkRecipe parse_network(Fields& parent, const json& value, const std::string& source,
                            const std::filesystem::path& base_dir) {
  Fields f(value, parent.at("network"), source);
  NetworkRecipe recipe;
  const json* plain = f.get("plain");
  const json* generate = f.get("netgenerate");
  const json* layout = f.get("generated");
  if ((plain != nullptr) + (generate != nullptr) + (layout != nullptr) != 1)
    f.fail(f.at("plain"),
           "give exactly one of network.plain (SUMO plain XML), network.netgenerate (options) or network.generated "
           "(a layout family)");
  if (layout) {
    recipe.source = parse_layout(f, *layout, source);
  } else if (plain) {
    Fields p(*plain, f.at("plain"), source);
    PlainNetwork net;
    net.nodes = existing_file(p, "nodes", p.require("nodes"), base_dir);
    net.edges = existing_file(p, "edges", p.require("edges"), base_dir);
    if (const json* c = p.get("connections")) net.connections = existing_file(p, "connections", *c, base_dir);
    if (const json* t = p.get("types")) net.types = existing_file(p, "types", *t, base_dir);
    p.finish();
    recipe.source = std::move(net);
  } else {
    GeneratedNetwork net;
    if (!generate->is_array() || generate->empty())
      f.fail(f.at("netgenerate"), "must be a non-empty array of netgenerate options, e.g. [\"--grid\"]");
    net.options = f.strings("netgenerate");
    reject_owned_options(f, "netgenerate", net.options);
    if (std::find(net.options.begin(), net.options.end(), "--turn-lanes") != net.options.end())
      f.fail(f.at("netgenerate"),
             "--turn-lanes splits edges so cars jump into turn lanes without a lane change (DESIGN.md); build such "
             "networks from plain XML with explicit connections instead");
    recipe.source = std::move(net);
  }
  if (const json* r = f.get("rotate_deg")) recipe.rotate_deg = f.range("rotate_deg", *r);
  recipe.netconvert_options = f.strings("netconvert_options");
  reject_owned_options(f, "netconvert_options", recipe.netconvert_options);
  recipe.seed = f.optional_unsigned("seed");
  f.finish();
  return recipe;
}

VehicleType parse_vehicle_type(const json& value, const std::string& path, const std::string& source) {
  Fields f(value, path, source);
  VehicleType type;
  type.id = f.string("id", f.require("id"));
  if (const auto vclass = f.optional_string("vclass")) type.vclass = *vclass;
  if (!allowed_vclasses.contains(type.vclass))
    f.fail(f.at("vclass"), fmt::format("unknown vehicle class '{}' (passenger, truck, bus, delivery, coach, trailer, "
                                       "evehicle, taxi)",
                                       type.vclass));
  if (const auto p = f.optional_number("probability")) type.probability = *p;
  if (const json* attributes = f.get("attributes")) {
    Fields a(*attributes, f.at("attributes"), source);
    for (const auto& [key, v] : attributes->items()) {
      if (!allowed_vtype_attributes.contains(key))
        a.fail(a.at(key), "not an allowed SUMO vType attribute (scenarios/README.md lists them)");
      type.attributes[key] = a.attribute_text(key, v);
      a.get(key);
    }
    a.finish();
  }
  f.finish();
  return type;
}

Flow parse_flow(const json& value, const std::string& path, const std::string& source) {
  Fields f(value, path, source);
  Flow flow;
  flow.from = f.string("from", f.require("from"));
  flow.to = f.string("to", f.require("to"));
  flow.via = f.strings("via");
  flow.vehicles_per_hour = f.number("vehicles_per_hour", f.require("vehicles_per_hour"));
  flow.begin_s = f.optional_number("begin_s");
  flow.end_s = f.optional_number("end_s");
  if (const json* lane = f.get("depart_lane")) flow.depart_lane = f.attribute_text("depart_lane", *lane);
  if (const json* speed = f.get("depart_speed")) flow.depart_speed = f.attribute_text("depart_speed", *speed);
  flow.type = f.optional_string("type");
  f.finish();
  return flow;
}

RandomTrips parse_random_trips(Fields& parent, const json& value, const std::string& source) {
  Fields f(value, parent.at("random_trips"), source);
  RandomTrips trips;
  trips.period_s = f.number("period_s", f.require("period_s"));
  if (const auto b = f.optional_unsigned("binomial"))
    trips.binomial = static_cast<int>(std::min<std::uint64_t>(*b, 1000));
  if (const auto x = f.optional_number("fringe_factor")) trips.fringe_factor = *x;
  if (const auto x = f.optional_number("min_distance_m")) trips.min_distance_m = *x;
  if (const json* lane = f.get("depart_lane")) trips.depart_lane = f.attribute_text("depart_lane", *lane);
  if (const json* speed = f.get("depart_speed")) trips.depart_speed = f.attribute_text("depart_speed", *speed);
  f.finish();
  return trips;
}

DriverBehaviourParams parse_driver_behaviour(Fields& parent, const json& value, const std::string& source) {
  Fields f(value, parent.at("driver_behaviour"), source);
  DriverBehaviourParams params;
  for (const auto& [key, v] : value.items()) {
    f.get(key);
    try {
      if (v.is_boolean())
        set_driver_behaviour_param(params, key, v.get<bool>());
      else
        set_driver_behaviour_param(params, key, f.number(key, v));
    } catch (const ConfigError& e) {
      f.fail(f.at(key), e.what());
    }
  }
  f.finish();
  return params;
}

long line_of(std::string_view text, std::size_t byte) {
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + std::min(byte, text.size()), '\n'));
}

bool plain_identifier(std::string_view id) {
  return !id.empty() && std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == '#';
  });
}

}  // namespace

void Scenario::validate() const {
  const auto fail = [&](const std::string& what) {
    throw ConfigError(fmt::format("scenario {}: {}", name.empty() ? file.string() : name, what));
  };
  if (!plain_identifier(name)) fail("name must be a non-empty identifier (letters, digits, _ - . #)");
  if (!(duration_s > 0 && duration_s <= 86400))
    fail(fmt::format("duration_s must be in (0, 86400], got {}", duration_s));
  if (!(step_s > 0 && step_s <= 1)) fail(fmt::format("step_s must be in (0, 1], got {}", step_s));
  if (!(lane_change_duration_s.min > 0 && lane_change_duration_s.max <= 30))
    fail("lane_change_duration_s must lie in (0, 30] s: lane changes have to take time (DESIGN.md)");
  if (lane_change_duration_s.min > lane_change_duration_s.max) fail("lane_change_duration_s: min > max");
  if (network.rotate_deg.min > network.rotate_deg.max) fail("network.rotate_deg: min > max");
  if (vehicle_types.empty()) fail("vehicle_types must list at least one type");
  std::set<std::string, std::less<>> type_ids;
  double total_probability = 0;
  for (const VehicleType& type : vehicle_types) {
    if (!plain_identifier(type.id)) fail(fmt::format("vehicle type id '{}' must be an identifier", type.id));
    if (!type_ids.insert(type.id).second) fail(fmt::format("vehicle type id '{}' appears twice", type.id));
    if (type.id == "mix") fail("vehicle type id 'mix' is reserved for the type distribution");
    if (!(type.probability >= 0)) fail(fmt::format("vehicle type {}: probability must be >= 0", type.id));
    total_probability += type.probability;
  }
  if (!(total_probability > 0)) fail("vehicle type probabilities sum to 0");
  const bool generated_layout = std::holds_alternative<LayoutRecipe>(network.source);
  // A generated layout's edge ids are known only once it is drawn: it brings flows over all its entry-exit pairs.
  if (generated_layout && !flows.empty())
    fail("flows: a network.generated layout makes its own flows (every entry-exit pair); use random_trips for more");
  if (flows.empty() && !random_trips && !generated_layout) fail("no demand: give flows, random_trips or both");
  for (std::size_t i = 0; i < flows.size(); ++i) {
    const Flow& flow = flows[i];
    const std::string which = fmt::format("flows[{}] ({} -> {})", i, flow.from, flow.to);
    if (!plain_identifier(flow.from) || !plain_identifier(flow.to)) fail(which + ": from/to must be edge ids");
    for (const std::string& edge : flow.via)
      if (!plain_identifier(edge)) fail(which + ": via must hold edge ids");
    if (!(flow.vehicles_per_hour > 0 && flow.vehicles_per_hour <= 3600))
      fail(which + fmt::format(": vehicles_per_hour must be in (0, 3600], got {}", flow.vehicles_per_hour));
    if (flow.begin_s && !(*flow.begin_s >= 0)) fail(which + ": begin_s must be >= 0");
    if (flow.begin_s && flow.end_s && !(*flow.end_s > *flow.begin_s)) fail(which + ": end_s must be after begin_s");
    if (flow.type && !type_ids.contains(*flow.type))
      fail(which + fmt::format(": unknown vehicle type '{}'", *flow.type));
  }
  if (random_trips) {
    if (!(random_trips->period_s > 0)) fail("random_trips.period_s must be > 0");
    if (random_trips->binomial && *random_trips->binomial < 1) fail("random_trips.binomial must be >= 1");
    if (!(random_trips->fringe_factor >= 1)) fail("random_trips.fringe_factor must be >= 1");
    if (!(random_trips->min_distance_m >= 0)) fail("random_trips.min_distance_m must be >= 0");
  }
  try {
    check_extra_sumo_options(sumo_options);
  } catch (const ConfigError& e) {
    fail(std::string("sumo_options: ") + e.what());
  }
  try {
    driver_behaviour.validate();
  } catch (const ConfigError& e) {
    fail(e.what());
  }
}

Scenario parse_scenario(std::string_view json_text, const std::string& source, const std::filesystem::path& base_dir) {
  json root;
  try {
    root = parse_json_strict(json_text, source);  // a key given twice is an error, not "the last wins"
  } catch (const json::parse_error& e) {
    throw InputError(source, line_of(json_text, e.byte), fmt::format("not valid JSON: {}", e.what()));
  }
  Fields f(root, "", source);
  Scenario s;
  s.name = f.string("name", f.require("name"));
  if (const auto d = f.optional_string("description")) s.description = *d;
  if (const auto seed = f.optional_unsigned("seed")) s.seed = *seed;
  s.duration_s = f.number("duration_s", f.require("duration_s"));
  if (const auto step = f.optional_number("step_s")) s.step_s = *step;
  if (const json* lcd = f.get("lane_change_duration_s"))
    s.lane_change_duration_s = f.range("lane_change_duration_s", *lcd);
  s.network = parse_network(f, f.require("network"), source, base_dir);

  const json& types = f.require("vehicle_types");
  if (!types.is_array()) f.fail("vehicle_types", "must be an array of vehicle types");
  for (std::size_t i = 0; i < types.size(); ++i)
    s.vehicle_types.push_back(parse_vehicle_type(types[i], fmt::format("vehicle_types[{}]", i), source));
  if (const json* flows = f.get("flows")) {
    if (!flows->is_array()) f.fail("flows", "must be an array of flows");
    for (std::size_t i = 0; i < flows->size(); ++i)
      s.flows.push_back(parse_flow((*flows)[i], fmt::format("flows[{}]", i), source));
  }
  if (const json* trips = f.get("random_trips")) s.random_trips = parse_random_trips(f, *trips, source);
  s.sumo_options = f.strings("sumo_options");
  if (const json* d = f.get("driver_behaviour")) s.driver_behaviour = parse_driver_behaviour(f, *d, source);
  f.finish();
  try {
    s.validate();
  } catch (const ConfigError& e) {
    throw InputError(source, std::nullopt, e.what());
  }
  return s;
}

Scenario read_scenario(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), std::nullopt, "scenario file not found");
  Scenario s = parse_scenario(read_file(path), path.string(), path.parent_path());
  s.file = path;
  return s;
}

}  // namespace actseq::sim
