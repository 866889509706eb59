// Synthetic scenes on the three-lane corridor and a small Argoverse 1 folder made of them, for the dataset builds.
//
//   y=7.0   a2 ===============> b2 ===============>
//   y=3.5   a1 ===============> b1 ===============>      a car "agent" drives lane 0 at 10 m/s from x = x0;
//   y=0.0   a0 ===============> b0 ===============>      "ahead" follows 20 m in front, "far" is 300 m away
//           x=0               x=100              x=200
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "actseq/data/track.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/test/scratch_dir.hpp"  // ScratchDir: each test's own temp folder

namespace actseq::test {

struct CarSpec {
  std::string id;
  data::ObjectType type = data::ObjectType::others;
  double x0_m = 10;
  double y0_m = 0;
  double speed_mps = 10;
  // Lane change to the left lane (+3.5 m) starting this long after the first sample, taking 2.5 s.
  std::optional<double> change_left_after_s;
  double t_first_s = 100.0;
  std::size_t samples = 50;  // 10 Hz
};

data::Track car(const CarSpec& spec);

// A 5 s Argoverse-like scene: "agent" (AGENT), "ahead" (OTHERS) and "far" (OTHERS, 300 m away), city `city`.
data::Scene corridor_scene(double agent_x0_m, bool agent_changes_lane, const std::string& city = "TST");

// Writes the corridor as ROOT/maps/pruned_argoverse_TST_1_vector_map.xml and CSV files:
//   train/data/1..7.csv: 1-5 labelable (2 and 4 change lanes), 6 is not a CSV, 7 drives off the map
//   val/data/1..3.csv:   labelable (2 changes lanes)
//   test_obs/data/1..2.csv: 2 s files
// Returns ROOT/maps.
std::filesystem::path write_argoverse_folder(const std::filesystem::path& root);

// Every file under `dir` (relative path -> contents), for byte-identity checks.
std::vector<std::pair<std::string, std::string>> folder_contents(const std::filesystem::path& dir);

}  // namespace actseq::test
