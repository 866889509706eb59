#include "actseq/pipeline/sample_raster.hpp"

#include <fmt/format.h>

#include <memory>
#include <numbers>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/raster.hpp"
#include "actseq/render/raster_grid.hpp"

namespace actseq::pipeline {

namespace {
constexpr double kStepS = 0.1;  // observed steps are 10 Hz; the last one is t0
}  // namespace

SampleRaster draw_sample_raster(const SampleRasterRequest& request) {
  IoPaths paths;
  paths.input_folder("--data", request.dataset).output_file("--out", request.out);
  if (!request.config.empty()) paths.input_file("--config", request.config);
  paths.check();
  predictor::RasterSpec spec;
  spec.resolution_px = request.resolution_px;
  if (!request.config.empty()) spec = predictor::read_model_config(request.config).raster_spec();
  const predictor::Rasterizer rasterizer(spec);

  const data::DatasetReader reader(request.dataset);
  if (!reader.has_split(request.split)) reader.size(request.split);  // throws, naming the splits it has
  const std::size_t size = reader.size(request.split);
  if (request.sample >= size)
    throw ConfigError(size == 0 ? fmt::format("--sample {}: split '{}' has no samples", request.sample, request.split)
                                : fmt::format("--sample {}: split '{}' has {} samples (0..{})", request.sample,
                                              request.split, size, size - 1));
  const data::Sample sample = reader.get(request.split, request.sample);
  predictor::MapCache maps(reader);
  predictor::SampleDrawState drawn;
  std::vector<float> layers(spec.floats_per_sample());
  predictor::draw_sample(rasterizer, maps, sample, request.rotation_deg * std::numbers::pi / 180, layers, drawn);
  const std::vector<predictor::LaneSignal>& signals = drawn.sample_signals;

  render::RasterGridLayout layout;
  layout.resolution_px = spec.resolution_px;
  const std::size_t t0_step = predictor::raster_frame_steps.back();
  for (const std::size_t step : predictor::raster_frame_steps)
    layout.row_labels.push_back(  // + 0.0: t0 reads "0.0", not "-0.0"
        fmt::format("t = {:.1f} s (step {})", -kStepS * static_cast<double>(t0_step - step) + 0.0, step));
  for (const predictor::RasterChannel channel : spec.channels()) {
    layout.column_labels.emplace_back(predictor::to_string(channel));
    layout.signed_columns.push_back(predictor::is_signed(channel));
  }
  layout.signed_unit = spec.velocity_scale_mps;
  layout.signed_unit_name = "m/s";
  const bool lane_layers = spec.lane_layers != predictor::LaneLayers{};
  layout.unsigned_legend = lane_layers ? "0/1 layers" : "lanes, indicators";
  // Direction and signal layers hold +-1: the legend's +-10 m/s (the velocity scale) is +-1 for them.
  layout.signed_legend = lane_layers ? fmt::format("velocity (x: right, y: ahead); direction, signal: {:g} m/s = 1",
                                                   spec.velocity_scale_mps)
                                     : std::string("velocity (x: right, y: ahead)");
  layout.title = fmt::format("{} sample {}: {} ({} agents, map {})", request.split, request.sample,
                             data::sample_id(sample), sample.agents.size(), sample.map_key);
  layout.subtitle =
      fmt::format("{} x {} px over {:.0f} x {:.0f} m, {} at t0, heading up{}; future: {}", spec.resolution_px,
                  spec.resolution_px, spec.extent_m, spec.extent_m,
                  spec.forward_offset_m == 0 ? std::string("centred on the target")
                                             : fmt::format("{:.0f} m ahead of the target and {:.0f} m behind",
                                                           spec.extent_m / 2 + spec.forward_offset_m,
                                                           spec.extent_m / 2 - spec.forward_offset_m),
                  request.rotation_deg == 0 ? std::string() : fmt::format(", turned {:+.1f} deg", request.rotation_deg),
                  data::format_sequence(sample.ordered_future()));
  render::save_png(render::draw_raster_grid(layers, layout), request.out);
  return {data::sample_id(sample), sample.agents.size(), spec.resolution_px,
          predictor::missing_signals_note(reader, spec), signals.size()};
}

}  // namespace actseq::pipeline
