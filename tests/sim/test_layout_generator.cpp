// Generated road layouts (no SUMO): deterministic per seed, another seed another geometry, connections that hold
// together, and scenario files whose bad layout ranges are refused naming the JSON path.
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/sim/layout_generator.hpp"
#include "actseq/sim/scenario.hpp"

namespace actseq::sim {
namespace {

const std::filesystem::path scenario_dir = ACTSEQ_SCENARIO_DIR;

LayoutRecipe recipe_of(LayoutFamily family) { return {family, default_layout_ranges(family)}; }

// edge id -> lane count, from the generated <edges>.
std::map<std::string, int> lanes_by_edge(const GeneratedLayout& layout) {
  std::map<std::string, int> lanes;
  const std::regex edge(R"re(<edge id="([^"]+)" from="[^"]+" to="[^"]+" numLanes="(\d+)")re");
  for (auto it = std::sregex_iterator(layout.edges_xml.begin(), layout.edges_xml.end(), edge);
       it != std::sregex_iterator(); ++it)
    lanes[(*it)[1]] = std::stoi((*it)[2]);
  return lanes;
}

struct ConnectionRow {
  std::string from;
  std::string to;
  int from_lane;
  int to_lane;
};
std::vector<ConnectionRow> connections_of(const GeneratedLayout& layout) {
  std::vector<ConnectionRow> rows;
  const std::regex connection(R"re(from="([^"]+)" to="([^"]+)" fromLane="(\d+)" toLane="(\d+)")re");
  for (auto it = std::sregex_iterator(layout.connections_xml.begin(), layout.connections_xml.end(), connection);
       it != std::sregex_iterator(); ++it)
    rows.push_back({(*it)[1], (*it)[2], std::stoi((*it)[3]), std::stoi((*it)[4])});
  return rows;
}

TEST(LayoutGenerator, SameSeedGivesTheSameBytes) {
  for (const LayoutFamily family : all_layout_families()) {
    SCOPED_TRACE(std::string(to_string(family)));
    const GeneratedLayout a = generate_layout(recipe_of(family), 42);
    const GeneratedLayout b = generate_layout(recipe_of(family), 42);
    EXPECT_EQ(a.nodes_xml, b.nodes_xml);
    EXPECT_EQ(a.edges_xml, b.edges_xml);
    EXPECT_EQ(a.connections_xml, b.connections_xml);
    EXPECT_EQ(a.description_json, b.description_json);
  }
}

TEST(LayoutGenerator, OtherSeedsGiveOtherGeometryLegCountsAndLanes) {
  for (const LayoutFamily family : all_layout_families()) {
    SCOPED_TRACE(std::string(to_string(family)));
    std::set<std::string> geometries;
    std::set<int> lane_counts;
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
      const GeneratedLayout layout = generate_layout(recipe_of(family), seed);
      geometries.insert(layout.nodes_xml + layout.edges_xml);
      for (const auto& [edge, lanes] : lanes_by_edge(layout)) lane_counts.insert(lanes);
    }
    EXPECT_EQ(geometries.size(), 30u);  // not one net rotated: rotation is netconvert's, after this
    EXPECT_GE(lane_counts.size(), 2u);
  }
  // The single junctions draw 3, 4 and 5 legs.
  std::set<std::size_t> legs;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const auto d =
        nlohmann::json::parse(generate_layout(recipe_of(LayoutFamily::signal_junction), seed).description_json);
    legs.insert(d["junctions"][0]["legs"].get<std::size_t>());
  }
  EXPECT_EQ(legs, (std::set<std::size_t>{3, 4, 5}));
}

TEST(LayoutGenerator, ConnectionsStayInsideTheLanesAndEveryApproachLaneLeadsOn) {
  for (const LayoutFamily family : all_layout_families()) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      SCOPED_TRACE(std::string(to_string(family)) + " seed " + std::to_string(seed));
      const GeneratedLayout layout = generate_layout(recipe_of(family), seed);
      const auto lanes = lanes_by_edge(layout);
      std::set<std::pair<std::string, int>> connected_lanes;
      for (const ConnectionRow& c : connections_of(layout)) {
        ASSERT_TRUE(lanes.contains(c.from) && lanes.contains(c.to)) << c.from << " -> " << c.to;
        EXPECT_LT(c.from_lane, lanes.at(c.from));
        EXPECT_LT(c.to_lane, lanes.at(c.to));
        connected_lanes.insert({c.from, c.from_lane});
      }
      // Every lane into a junction (J...) has a connection: a lane that ends does so before, at a split node.
      for (const auto& [edge, count] : lanes) {
        if (edge.find("-J") == std::string::npos) continue;
        for (int lane = 0; lane < count; ++lane) EXPECT_TRUE(connected_lanes.contains({edge, lane})) << edge << lane;
      }
      // Flows: every pair once, never back up the road it came from.
      std::set<std::pair<std::string, std::string>> pairs;
      for (const LayoutFlow& flow : layout.flows) {
        EXPECT_TRUE(pairs.insert({flow.from, flow.to}).second);
        EXPECT_GT(flow.vehicles_per_hour, 0);
        const auto dash = flow.from.find('-');
        EXPECT_NE(flow.to, flow.from.substr(dash + 1) + "-" + flow.from.substr(0, dash));
      }
      EXPECT_GE(pairs.size(), family == LayoutFamily::merge_road ? 2u : 6u);
    }
  }
}

TEST(LayoutGenerator, DescriptionNamesTheFamilyAndWhatWasDrawn) {
  const auto d = nlohmann::json::parse(generate_layout(recipe_of(LayoutFamily::junction_row), 3).description_json);
  EXPECT_EQ(d["family"], "junction_row");
  EXPECT_EQ(d["layout_seed"], 3);
  EXPECT_GE(d["junctions"].size(), 2u);
  EXPECT_LE(d["junctions"].size(), 4u);
  EXPECT_FALSE(d["approaches"].empty());
  EXPECT_TRUE(d["approaches"][0].contains("layout"));
}

TEST(LayoutGenerator, AFixedLaneCountIsKeptOnEveryRoad) {
  LayoutRecipe recipe = recipe_of(LayoutFamily::priority_junction);
  recipe.ranges.lanes = {3, 3};
  recipe.ranges.bay_share = {0, 0};
  recipe.ranges.drop_share = {0, 0};
  for (const auto& [edge, lanes] : lanes_by_edge(generate_layout(recipe, 9))) EXPECT_EQ(lanes, 3) << edge;
}

// ---- scenario files ----

std::string layout_scenario(const std::string& generated, const std::string& extra = "") {
  return R"({"name": "gen", "duration_s": 10, "network": {"generated": )" + generated +
         R"(}, "vehicle_types": [{"id": "car"}])" + extra + "}";
}

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "gen.json", scenario_dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LayoutScenario, ShippedGeneratedScenariosParseWithTheirFamily) {
  for (const LayoutFamily family : all_layout_families()) {
    const std::string name = "generated_" + std::string(to_string(family));
    SCOPED_TRACE(name);
    const Scenario s = read_scenario(scenario_dir / (name + ".json"));
    EXPECT_EQ(s.name, name);  // the map keys start with it: `--exclude-maps generated_<family>-`
    ASSERT_TRUE(std::holds_alternative<LayoutRecipe>(s.network.source));
    EXPECT_EQ(std::get<LayoutRecipe>(s.network.source).family, family);
    EXPECT_TRUE(s.flows.empty());
  }
}

TEST(LayoutScenario, OnlyFamilyGivesTheFamilyDefaults) {
  const Scenario s = parse_scenario(layout_scenario(R"({"family": "merge_road"})"), "gen.json", scenario_dir);
  const auto& recipe = std::get<LayoutRecipe>(s.network.source);
  EXPECT_EQ(recipe.family, LayoutFamily::merge_road);
  EXPECT_DOUBLE_EQ(recipe.ranges.lanes.min, default_layout_ranges(LayoutFamily::merge_road).lanes.min);
}

TEST(LayoutScenario, BadRangesAreRefusedNamingTheJsonPath) {
  EXPECT_NE(error_of(layout_scenario(R"({"family": "signal_junction", "lanes": {"min": 0, "max": 2}})"))
                .find("network.generated.lanes: [0, 2] is outside [1, 4]"),
            std::string::npos);
  EXPECT_NE(error_of(layout_scenario(R"({"family": "signal_junction", "legs": {"min": 3, "max": 4.5}})"))
                .find("network.generated.legs: [3, 4.5]: must be whole numbers"),
            std::string::npos);
  EXPECT_NE(error_of(layout_scenario(R"({"family": "signal_junction", "lanes": {"min": 3, "max": 2}})"))
                .find("network.generated.lanes: min 3 is larger than max 2"),
            std::string::npos);
  EXPECT_NE(error_of(layout_scenario(R"({"family": "junction_loop", "junctions": 2})"))
                .find("network.generated.junctions: [2, 2] is outside [3, 6]"),
            std::string::npos);
  EXPECT_NE(error_of(layout_scenario(R"({"family": "priority_junction", "events": 2})"))
                .find("network.generated.events: not a key of layout family priority_junction"),
            std::string::npos);
  EXPECT_NE(error_of(layout_scenario(R"({"family": "roundabout"})"))
                .find("network.generated.family: unknown layout family 'roundabout'"),
            std::string::npos);
  EXPECT_NE(error_of(layout_scenario(R"({"lanes": 2})")).find("network.generated.family: is required"),
            std::string::npos);
  // Edge ids exist only once the layout is drawn: the layout brings its own flows.
  EXPECT_NE(error_of(layout_scenario(R"({"family": "merge_road"})",
                                     R"(, "flows": [{"from": "a", "to": "b", "vehicles_per_hour": 10}])"))
                .find("a network.generated layout makes its own flows"),
            std::string::npos);
}

}  // namespace
}  // namespace actseq::sim
