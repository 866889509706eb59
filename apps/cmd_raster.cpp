// actseq raster: one dataset sample drawn as the network sees it (5 frames x 7 layers) into a labelled PNG grid.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/predictor/raster.hpp"
#include "actseq/render/raster_grid.hpp"
#include "commands.hpp"

namespace actseq::cli {

namespace {

struct RasterOptions {
  std::string dataset;
  std::size_t sample = 0;
  std::string split = "train";
  double rotation_deg = 0;
  int resolution_px = 128;
  std::string out_path;
};

constexpr double kStepS = 0.1;  // observed steps are 10 Hz; the last one is t0

void run_raster(const RasterOptions& options) {
  IoPaths().input_folder("--data", options.dataset).output_file("--out", options.out_path).check();
  predictor::RasterSpec spec;
  spec.resolution_px = options.resolution_px;
  const predictor::Rasterizer rasterizer(spec);

  const data::DatasetReader reader(options.dataset);
  if (!reader.has_split(options.split)) reader.size(options.split);  // throws, naming the splits it has
  const std::size_t size = reader.size(options.split);
  if (options.sample >= size)
    throw ConfigError(size == 0 ? fmt::format("--sample {}: split '{}' has no samples", options.sample, options.split)
                                : fmt::format("--sample {}: split '{}' has {} samples (0..{})", options.sample,
                                              options.split, size, size - 1));
  const data::Sample sample = reader.get(options.split, options.sample);
  predictor::MapCache maps(reader);
  const std::shared_ptr<const map::LaneGraph> lanes = maps.get(sample.map_key);

  std::vector<float> layers(spec.floats_per_sample());
  rasterizer.render(sample, lanes.get(), options.rotation_deg * std::numbers::pi / 180, layers);

  render::RasterGridLayout layout;
  layout.resolution_px = spec.resolution_px;
  const std::size_t t0_step = predictor::raster_frame_steps.back();
  for (const std::size_t step : predictor::raster_frame_steps)
    layout.row_labels.push_back(  // + 0.0: t0 reads "0.0", not "-0.0"
        fmt::format("t = {:.1f} s (step {})", -kStepS * static_cast<double>(t0_step - step) + 0.0, step));
  for (const predictor::RasterChannel channel : predictor::all_raster_channels) {
    layout.column_labels.emplace_back(predictor::to_string(channel));
    layout.signed_columns.push_back(predictor::is_velocity(channel));
  }
  layout.signed_unit = spec.velocity_scale_mps;
  layout.signed_unit_name = "m/s";
  layout.unsigned_legend = "lanes, indicators";
  layout.signed_legend = "velocity (x: right, y: ahead)";
  layout.title = fmt::format("{} sample {}: {} ({} agents, map {})", options.split, options.sample,
                             data::sample_id(sample), sample.agents.size(), sample.map_key);
  layout.subtitle =
      fmt::format("{} x {} px over {:.0f} x {:.0f} m, centred on the target at t0, heading up{}; future: {}",
                  spec.resolution_px, spec.resolution_px, spec.extent_m, spec.extent_m,
                  options.rotation_deg == 0 ? std::string() : fmt::format(", turned {:+.1f} deg", options.rotation_deg),
                  data::format_sequence(sample.ordered_future()));
  render::save_png(render::draw_raster_grid(layers, layout), options.out_path);
  fmt::print("wrote {} ({} of {}, {} agents, {} x {} px)\n", options.out_path, data::sample_id(sample), options.split,
             sample.agents.size(), spec.resolution_px, spec.resolution_px);
}

}  // namespace

void register_raster_command(CLI::App& command) {
  auto options = std::make_shared<RasterOptions>();
  CLI::App* cmd = &command;
  cmd->add_option("--data", options->dataset, "Dataset folder (with manifest.json)")->required();
  cmd->add_option("--sample", options->sample, "Sample position in the split (0 .. size - 1)")->required();
  cmd->add_option("--split", options->split, "Split of the dataset")->capture_default_str();
  cmd->add_option("--rotation-deg", options->rotation_deg,
                  "Extra counter-clockwise rotation, as the training augmentation (+-5 deg) applies it")
      ->check(CLI::Range(-180.0, 180.0))
      ->capture_default_str();
  cmd->add_option("--resolution", options->resolution_px, "Raster side in pixels (the network's input)")
      ->check(CLI::Range(8, 512))
      ->capture_default_str();
  cmd->add_option("--out", options->out_path, "PNG file to write")->required();
  cmd->footer("Example:\n  actseq raster --data out/dataset-step6 --sample 12 --split val --out sample12.png");
  cmd->callback([options] { run_raster(*options); });
}

}  // namespace actseq::cli
