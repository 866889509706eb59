// What the Python module's tests need from C++ directly:
//   python_test_helper raster DATASET SPLIT INDEX OUT [MODEL_CONFIG]: one sample's raster as training draws it
//     (predictor::draw_sample; float32, [frame][layer][row][col], native byte order) into OUT, for the byte comparison;
//   python_test_helper with-truth DATASET OUT: a copy of DATASET whose samples carry simulator truth labels (each
//     future label moved one step later), as SUMO datasets have them, without running SUMO;
//   python_test_helper with-signals DATASET OUT: a copy of DATASET whose maps record traffic-light states (every lane
//     red from simulation step 1), as a SUMO build's signals, without running SUMO.
#include <algorithm>
#include <fstream>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/data/signals.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/raster.hpp"

namespace {

int dump_raster(int argc, char** argv) {
  const actseq::data::DatasetReader reader(argv[2]);
  actseq::predictor::RasterSpec spec;
  if (argc == 7) spec = actseq::predictor::read_model_config(argv[6]).raster_spec();
  const actseq::predictor::Rasterizer rasterizer(spec);
  const actseq::data::Sample sample = reader.get(argv[3], std::stoul(argv[4]));
  actseq::predictor::MapCache maps(reader);
  std::vector<float> layers(spec.floats_per_sample());
  actseq::predictor::SampleDrawState drawn;
  actseq::predictor::draw_sample(rasterizer, maps, sample, 0.0, layers, drawn);  // the production path
  std::ofstream out(argv[5], std::ios::binary);
  out.write(reinterpret_cast<const char*>(layers.data()), static_cast<std::streamsize>(layers.size() * sizeof(float)));
  return out ? 0 : 6;
}

// with-truth: truth labels added; with-signals: every lane of every map red from simulation step 1 (a SUMO build's
// signals.csv, without SUMO), the samples unchanged.
int copy_dataset(char** argv, bool add_signals) {
  const actseq::data::DatasetReader reader(argv[2]);
  actseq::data::DatasetBuildOptions options = reader.manifest().build;
  const std::vector<std::string> splits = reader.splits();
  options.unit_count = static_cast<std::uint32_t>(splits.size());
  if (!add_signals) options.parameters["truth"] = "future labels one step later (python_test_helper)";
  actseq::data::DatasetWriter writer(argv[3], options);
  actseq::predictor::MapCache maps(reader);
  for (const actseq::data::MapEntry& map : reader.manifest().maps) {
    writer.add_map_file(map.key, reader.map_path(map.key));
    if (!add_signals) continue;
    actseq::data::SignalRecord all_red;
    for (const actseq::map::Lane& lane : maps.get(map.key)->lanes())
      all_red.changes.push_back({1, lane.external_id, 'r'});
    std::sort(all_red.changes.begin(), all_red.changes.end(),
              [](const auto& a, const auto& b) { return a.lane_id < b.lane_id; });
    writer.add_signals(map.key, actseq::data::format_signal_record(all_red));
  }
  for (std::size_t unit = 0; unit < splits.size(); ++unit) {
    std::vector<actseq::data::Sample> samples;
    reader.for_each(splits[unit], [&](const actseq::data::Sample& sample) {
      actseq::data::Sample copy = sample;
      if (!add_signals) {
        std::vector<actseq::data::Action> truth(sample.future_labels.size());
        for (std::size_t k = 0; k < truth.size(); ++k) truth[k] = sample.future_labels[k == 0 ? 0 : k - 1];
        copy.truth_labels = truth;
      }
      samples.push_back(std::move(copy));
    });
    writer.write_unit(actseq::data::BuildUnit(static_cast<std::uint32_t>(unit)), splits[unit], samples);
  }
  writer.finalize();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string_view command = argc > 1 ? argv[1] : "";
  try {
    if (command == "raster" && (argc == 6 || argc == 7)) return dump_raster(argc, argv);
    if (command == "with-truth" && argc == 4) return copy_dataset(argv, false);
    if (command == "with-signals" && argc == 4) return copy_dataset(argv, true);
  } catch (const actseq::Error& e) {
    std::cerr << "python_test_helper: " << e.what() << "\n";
    return e.exit_code();
  }
  std::cerr << "usage: python_test_helper raster DATASET SPLIT INDEX OUT [MODEL_CONFIG] | with-truth DATASET OUT | "
               "with-signals DATASET OUT\n";
  return 2;
}
