// actseq calibrate (actseq-torch): fit a trained model's calibration (temperature + class bias) on a dataset split
// and store it in the model folder, its hashes recorded in model.json.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "actseq/training/calibrate_model.hpp"
#include "calibration_lines.hpp"
#include "commands.hpp"
#include "predict_progress.hpp"

namespace actseq::cli {

void register_calibrate_command(CLI::App& command) {
  auto args = std::make_shared<training::CalibrateOptions>();
  auto model = std::make_shared<std::string>();
  auto dataset = std::make_shared<std::string>();
  command.add_option("--model", *model, "Model folder (actseq train): calibration.json is written into it")->required();
  command.add_option("--data", *dataset, "Dataset folder to fit on")->required();
  command.add_option("--split", args->split, "Split to fit on: validation data the model was not trained on")
      ->capture_default_str();
  command.add_option("--threads", args->threads, "LibTorch threads")
      ->check(CLI::Range(1U, 256U))
      ->capture_default_str();
  command.footer(
      "Example:\n  actseq calibrate --model results/models/cpu --data out/dataset-s9 --split val\n"
      "Also the way to adopt a model folder from before content hashes: its config.json and weights.pt are taken as "
      "they are.\n");
  command.callback([args, model, dataset] {
    args->model = *model;
    args->dataset = *dataset;
    args->progress = predict_progress_printer();
    print_calibration(training::calibrate_model(*args), *model);
  });
}

}  // namespace actseq::cli
