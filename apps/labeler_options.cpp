#include "labeler_options.hpp"

namespace actseq::cli {

labeler::LabelerParams LabelerParamOptions::params() const {
  labeler::LabelerParams params =
      config_path.empty() ? labeler::LabelerParams{} : labeler::load_labeler_params(config_path);
  for (const std::string& assignment : overrides) labeler::apply_param_override(params, assignment);
  params.validate();
  return params;
}

void add_labeler_param_options(CLI::App& command, LabelerParamOptions& options) {
  command.add_option("--config", options.config_path,
                     "Labeler parameters as JSON ({\"smoother\":{..},\"lanes\":{..},\"actions\":{..},\"track\":{..}}); "
                     "missing keys keep their defaults (actseq label --print-config shows them all)");
  command.add_option("--set", options.overrides,
                     "Override one labeler parameter after --config, e.g. --set lanes.use_heading=false --set "
                     "actions.lane_change_profile=cosine (repeatable)");
}

}  // namespace actseq::cli
