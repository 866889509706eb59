#include "dataset_build_fixtures.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "actseq/core/atomic_file.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/test/map_builders.hpp"

namespace actseq::test {

namespace fs = std::filesystem;

data::Track car(const CarSpec& spec) {
  data::Track track{spec.id, spec.type, {}};
  for (std::size_t k = 0; k < spec.samples; ++k) {
    const double dt = 0.1 * static_cast<double>(k);
    double y = spec.y0_m;
    if (spec.change_left_after_s) y += 3.5 * std::clamp((dt - *spec.change_left_after_s) / 2.5, 0.0, 1.0);
    track.samples.push_back({spec.t_first_s + dt, spec.x0_m + spec.speed_mps * dt, y});
  }
  return track;
}

data::Scene corridor_scene(double agent_x0_m, bool agent_changes_lane, const std::string& city) {
  data::Scene scene;
  scene.city = city;
  CarSpec agent{.id = "agent", .type = data::ObjectType::agent, .x0_m = agent_x0_m};
  if (agent_changes_lane) agent.change_left_after_s = 2.2;  // t0 + 0.3 s .. t0 + 2.8 s: in the 3 s future
  scene.tracks.push_back(car(agent));
  scene.tracks.push_back(car({.id = "ahead", .x0_m = agent_x0_m + 20}));
  scene.tracks.push_back(car({.id = "far", .x0_m = agent_x0_m, .y0_m = 300}));
  return scene;
}

fs::path write_argoverse_folder(const fs::path& root) {
  const fs::path maps = root / "maps";
  map::write_argoverse1_xml(three_lane_corridor(), maps / "pruned_argoverse_TST_1_vector_map.xml");
  for (int i = 1; i <= 5; ++i)
    data::write_argoverse_csv(corridor_scene(5.0 * i, i % 2 == 0), root / "train" / "data" / fmt::format("{}.csv", i));
  write_file_atomically(root / "train" / "data" / "6.csv", "this is not an Argoverse file\n");
  data::Scene off_map = corridor_scene(10, false);
  for (auto& s : off_map.tracks[0].samples) s.y_m += 40;  // 40 m beside the corridor
  data::write_argoverse_csv(off_map, root / "train" / "data" / "7.csv");
  for (int i = 1; i <= 3; ++i)
    data::write_argoverse_csv(corridor_scene(3.0 + 7.0 * i, i == 2), root / "val" / "data" / fmt::format("{}.csv", i));
  for (int i = 1; i <= 2; ++i) {
    data::Scene short_scene = corridor_scene(10.0 * i, false);
    for (auto& t : short_scene.tracks) t.samples.resize(20);
    data::write_argoverse_csv(short_scene, root / "test_obs" / "data" / fmt::format("{}.csv", i));
  }
  return maps;
}

std::vector<std::pair<std::string, std::string>> folder_contents(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.emplace_back(fs::relative(e.path(), dir).generic_string(), read_file(e.path()));
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace actseq::test
