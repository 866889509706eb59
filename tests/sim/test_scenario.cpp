// Scenario files: the shipped ones parse, broken ones fail with an error naming the file and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/sim/scenario_build.hpp"

namespace actseq::sim {
namespace {

const std::filesystem::path scenario_dir = ACTSEQ_SCENARIO_DIR;

// A scenario whose network files are the shipped intersection; `extra` is spliced into the top-level object.
std::string minimal_scenario(const std::string& extra = "", const std::string& nodes = "intersection4.nod.xml") {
  return R"({
  "name": "mini", "duration_s": 10,)" +
         extra + R"(
  "network": {"plain": {"nodes": ")" +
         nodes + R"(", "edges": "intersection4.edg.xml"}},
  "vehicle_types": [{"id": "car"}],
  "flows": [{"from": "W2C", "to": "C2E", "vehicles_per_hour": 100}]
})";
}

Scenario parse(const std::string& text) { return parse_scenario(text, "mini.json", scenario_dir / "networks"); }

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Scenario, ShippedScenariosParseAndAreRotatedOffTheAxes) {
  for (const char* name : {"intersection4", "arterial", "grid_town", "irregular"}) {
    SCOPED_TRACE(name);
    const Scenario s = read_scenario(scenario_dir / (std::string(name) + ".json"));
    EXPECT_EQ(s.name, name);
    EXPECT_DOUBLE_EQ(s.step_s, 0.1);
    EXPECT_GE(s.lane_change_duration_s.min, 2.0);
    EXPECT_LE(s.lane_change_duration_s.max, 5.0);
    EXPECT_GE(s.vehicle_types.size(), 3u);  // passenger / truck / bus mix
    // Every seed gets a rotation that is not a multiple of 90 degrees.
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const double r = draw_run_values(s, seed).rotate_deg;
      EXPECT_GT(std::abs(std::remainder(r, 90.0)), 1.0) << "seed " << seed;
    }
  }
}

TEST(Scenario, MinimalScenarioGetsTheDocumentedDefaults) {
  const Scenario s = parse(minimal_scenario());
  EXPECT_EQ(s.seed, 1u);
  EXPECT_DOUBLE_EQ(s.lane_change_duration_s.min, 2.0);
  EXPECT_DOUBLE_EQ(s.lane_change_duration_s.max, 5.0);
  ASSERT_TRUE(std::holds_alternative<PlainNetwork>(s.network.source));
  EXPECT_TRUE(std::get<PlainNetwork>(s.network.source).nodes.is_absolute());
  EXPECT_EQ(s.flows[0].depart_lane, "random");
  EXPECT_EQ(s.vehicle_types[0].vclass, "passenger");
}

TEST(Scenario, RunDrawsDependOnTheSeedOnlyAndStayInRange) {
  const Scenario s = parse(minimal_scenario());
  const RunDraws a = draw_run_values(s, 5);
  const RunDraws b = draw_run_values(s, 5);
  const RunDraws c = draw_run_values(s, 6);
  EXPECT_EQ(a.lane_change_duration_s, b.lane_change_duration_s);
  EXPECT_EQ(a.sumo_seed, b.sumo_seed);
  EXPECT_NE(a.lane_change_duration_s, c.lane_change_duration_s);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const double d = draw_run_values(s, seed).lane_change_duration_s;
    EXPECT_GE(d, 2.0);
    EXPECT_LE(d, 5.0);
  }
}

TEST(Scenario, JsonSyntaxErrorNamesFileAndLine) {
  const std::string message = error_of("{\n  \"name\": \"x\",\n  \"duration_s\": ,\n}");
  EXPECT_NE(message.find("mini.json:3"), std::string::npos) << message;
  EXPECT_NE(message.find("not valid JSON"), std::string::npos) << message;
}

TEST(Scenario, UnknownKeyIsReportedWithItsPath) {
  const std::string text = R"({"name": "mini", "duration_s": 10,
    "network": {"plain": {"nodes": "intersection4.nod.xml", "edges": "intersection4.edg.xml"}},
    "vehicle_types": [{"id": "car", "atributes": {}}],
    "flows": [{"from": "W2C", "to": "C2E", "vehicles_per_hour": 100}]})";
  const std::string message = error_of(text);
  EXPECT_NE(message.find("vehicle_types[0].atributes: unknown key"), std::string::npos) << message;
}

TEST(Scenario, MissingNetworkFileIsAnInputErrorNamingIt) {
  const std::string message = error_of(minimal_scenario("", "no_such.nod.xml"));
  EXPECT_NE(message.find("network.plain.nodes"), std::string::npos) << message;
  EXPECT_NE(message.find("no_such.nod.xml not found"), std::string::npos) << message;
}

TEST(Scenario, MissingScenarioFile) { EXPECT_THROW(read_scenario(scenario_dir / "nope.json"), InputError); }

TEST(Scenario, RejectsWhatWouldBreakTheGroundTruth) {
  EXPECT_NE(
      error_of(minimal_scenario(R"("sumo_options": ["--lateral-resolution", "0.8"],)")).find("lateral-resolution"),
      std::string::npos);
  EXPECT_NE(error_of(minimal_scenario(R"("sumo_options": ["--remote-port", "8813"],)")).find("TraCI client"),
            std::string::npos);
  EXPECT_NE(error_of(minimal_scenario(R"("sumo_options": ["--seed=3"],)")).find("--seed is set by actseq"),
            std::string::npos);
  EXPECT_NE(error_of(minimal_scenario(R"("lane_change_duration_s": 0,)")).find("lane_change_duration_s"),
            std::string::npos);
  const std::string turn_lanes = R"({"name": "g", "duration_s": 10,
    "network": {"netgenerate": ["--grid", "--turn-lanes", "1"]},
    "vehicle_types": [{"id": "car"}], "random_trips": {"period_s": 1}})";
  EXPECT_NE(error_of(turn_lanes).find("--turn-lanes"), std::string::npos);
  const std::string owned = R"({"name": "g", "duration_s": 10,
    "network": {"netgenerate": ["--grid", "--output-file", "x.net.xml"]},
    "vehicle_types": [{"id": "car"}], "random_trips": {"period_s": 1}})";
  EXPECT_NE(error_of(owned).find("--output-file is set by actseq"), std::string::npos);
}

TEST(Scenario, ValuesOutOfRangeAndWrongTypes) {
  EXPECT_NE(error_of(minimal_scenario(R"("step_s": 2,)")).find("step_s"), std::string::npos);
  EXPECT_NE(error_of(minimal_scenario(R"("seed": -1,)")).find("seed: must be a non-negative integer"),
            std::string::npos);
  const std::string bad_vclass = R"({"name": "mini", "duration_s": 10,
    "network": {"plain": {"nodes": "intersection4.nod.xml", "edges": "intersection4.edg.xml"}},
    "vehicle_types": [{"id": "car", "vclass": "tank"}],
    "flows": [{"from": "W2C", "to": "C2E", "vehicles_per_hour": 100}]})";
  EXPECT_NE(error_of(bad_vclass).find("unknown vehicle class 'tank'"), std::string::npos);
  const std::string no_demand = R"({"name": "mini", "duration_s": 10,
    "network": {"plain": {"nodes": "intersection4.nod.xml", "edges": "intersection4.edg.xml"}},
    "vehicle_types": [{"id": "car"}]})";
  EXPECT_NE(error_of(no_demand).find("no demand"), std::string::npos);
  const std::string bad_attribute = R"({"name": "mini", "duration_s": 10,
    "network": {"plain": {"nodes": "intersection4.nod.xml", "edges": "intersection4.edg.xml"}},
    "vehicle_types": [{"id": "car", "attributes": {"laneChangeModel": "SL2015"}}],
    "flows": [{"from": "W2C", "to": "C2E", "vehicles_per_hour": 100}]})";
  EXPECT_NE(error_of(bad_attribute).find("laneChangeModel: not an allowed SUMO vType attribute"), std::string::npos);
}

}  // namespace
}  // namespace actseq::sim
