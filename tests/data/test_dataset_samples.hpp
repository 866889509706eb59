// Samples and small datasets built in code for the dataset tests (data and CLI), plus folder comparison.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/data/sample.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::test {

namespace fs = std::filesystem;
using data::Action;

using TempDir = ScratchDir;

// The message of the actseq::Error that `action` throws, or "(no error)".
inline std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// `count` steps of cruise, then `action` for `length` steps, then cruise to the end of the 30-step horizon.
inline std::vector<Action> labels_with(Action action, std::size_t start, std::size_t length) {
  std::vector<Action> labels(30, Action::cruise);
  for (std::size_t k = start; k < start + length && k < labels.size(); ++k) labels[k] = action;
  return labels;
}

// A target driving east at 10 m/s with two neighbours (one of them only in the last 5 observed steps).
inline data::Sample synthetic_sample(const std::string& scene, int number, std::vector<Action> labels) {
  data::Sample s;
  s.scene = scene;
  s.target_id = "veh-" + std::to_string(number);
  s.t0_s = 100.0 + number;
  s.map_key = "TEST.xml";
  s.origin_x_m = 1000.0 + 25.0 * number;
  s.origin_y_m = 2000.0 - 3.5 * number;
  data::AgentHistory target{s.target_id, data::ObjectType::agent, {}};
  data::AgentHistory leader{"veh-lead-" + std::to_string(number), data::ObjectType::others, {}};
  data::AgentHistory joiner{"veh-join-" + std::to_string(number), data::ObjectType::av, {}};
  for (int k = 0; k < 20; ++k) {
    const float back = static_cast<float>(19 - k);  // steps before t0
    target.observed.push_back(data::AgentState{-1.0f * back, 0.01f * static_cast<float>(number), 10.0f, 0.0f});
    leader.observed.push_back(data::AgentState{30.0f - 0.8f * back, 3.5f, 8.0f, 0.1f * static_cast<float>(number)});
    joiner.observed.push_back(k >= 15 ? std::optional(data::AgentState{-20.0f, -3.5f, 12.0f, 0.0f}) : std::nullopt);
  }
  s.agents = {leader, target, joiner};
  s.target = 1;
  s.future_labels = std::move(labels);
  for (int k = 1; k <= 30; ++k) s.future_positions.push_back({1.0f * static_cast<float>(k), 0.0f});
  return s;
}

struct SmallUnit {
  std::string split;
  std::vector<data::Sample> samples;
  data::WindowCounts excluded;
};

// Four units, two splits: the dataset of the golden fixture (tests/fixtures/dataset/golden_small.json).
inline std::vector<SmallUnit> small_units() {
  using A = Action;
  std::vector<SmallUnit> units(4);
  units[0] = {"train",
              {synthetic_sample("scene-000", 0, labels_with(A::cruise, 0, 0)),
               synthetic_sample("scene-000", 1, labels_with(A::turn_left, 10, 15)),
               synthetic_sample("scene-001", 2, labels_with(A::change_left, 12, 10))},
              {}};
  units[1] = {"val",
              {synthetic_sample("scene-100", 3, labels_with(A::turn_right, 0, 30)),
               synthetic_sample("scene-101", 4, labels_with(A::cruise, 0, 0))},
              {{"gap over 0.3 s in the target track", 1}}};
  units[2] = {"train",
              {synthetic_sample("scene-002", 5, labels_with(A::change_right, 5, 8)),
               synthetic_sample("scene-003", 6, labels_with(A::cruise, 0, 0))},
              {{"unconnected lane transition", 2}}};
  units[3] = {"train",
              {synthetic_sample("scene-004", 7, labels_with(A::turn_left, 0, 20)),
               synthetic_sample("scene-004", 8, labels_with(A::cruise, 0, 0))},
              {{"gap over 0.3 s in the target track", 1}, {"off map", 1}}};
  units[3].samples[1].truth_labels = labels_with(A::change_left, 3, 4);
  return units;
}

inline data::DatasetBuildOptions small_build_options() {
  data::DatasetBuildOptions options;
  options.unit_count = 4;
  options.parameters = {{"source", "synthetic test samples"}, {"seed", "7"}};
  return options;
}

inline constexpr std::string_view kSmallMap = "<map>a stand-in for an Argoverse 1 vector map</map>\n";

inline void write_small_unit(data::DatasetWriter& writer, std::size_t unit, const std::vector<SmallUnit>& units) {
  writer.write_unit(data::BuildUnit{static_cast<std::uint32_t>(unit)}, units[unit].split, units[unit].samples,
                    units[unit].excluded);
}

// Builds the small dataset in `out` (units in order, one go) and returns its manifest.
inline data::Manifest build_small_dataset(const fs::path& out, const std::vector<SmallUnit>& units = small_units()) {
  data::DatasetWriter writer(out, small_build_options());
  writer.add_map("TEST.xml", kSmallMap);
  for (std::size_t u = 0; u < units.size(); ++u) write_small_unit(writer, u, units);
  return writer.finalize();
}

// Every regular file under `root` by relative path, with its bytes: two folders are byte-identical iff equal.
inline std::map<std::string, std::string> folder_contents(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(root))
    if (entry.is_regular_file()) files[fs::relative(entry.path(), root).string()] = read_file(entry.path());
  return files;
}

}  // namespace actseq::test
