// actseq raster: one dataset sample drawn as the network sees it (5 frames x its layers) into a labelled PNG grid.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "actseq/pipeline/sample_raster.hpp"
#include "commands.hpp"

namespace actseq::cli {

namespace {

struct RasterOptions {
  std::string dataset;
  std::size_t sample = 0;
  std::string split = "train";
  double rotation_deg = 0;
  int resolution_px = 128;
  std::string config;
  std::string out_path;
};

void run_raster(const RasterOptions& options) {
  const pipeline::SampleRaster raster =
      pipeline::draw_sample_raster({options.dataset, options.split, options.sample, options.rotation_deg,
                                    options.resolution_px, options.config, options.out_path});
  if (!raster.signals_note.empty()) fmt::print(stderr, "actseq: note: {}\n", raster.signals_note);
  fmt::print("wrote {} ({} of {}, {} agents, {} x {} px{})\n", options.out_path, raster.sample_id, options.split,
             raster.agents, raster.resolution_px, raster.resolution_px,
             raster.signal_states == 0 ? std::string()
                                       : fmt::format(", {} junction-lane signal states", raster.signal_states));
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
  CLI::Option* resolution =
      cmd->add_option("--resolution", options->resolution_px, "Raster side in pixels (the network's input)")
          ->check(CLI::Range(8, 512))
          ->capture_default_str();
  cmd->add_option("--config", options->config,
                  "Model config whose raster to draw (resolution, crop, input groups, lane layers), e.g. "
                  "configs/ablation/cpu-all.json")
      ->excludes(resolution);
  cmd->add_option("--out", options->out_path, "PNG file to write")->required();
  cmd->footer("Example:\n  actseq raster --data out/dataset-step6 --sample 12 --split val --out sample12.png");
  cmd->callback([options] { run_raster(*options); });
}

}  // namespace actseq::cli
