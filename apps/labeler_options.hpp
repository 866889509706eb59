// The labeler's --config and --set options, declared once for every command that labels (label, check-labeler,
// dataset build).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "actseq/labeler/params.hpp"

namespace actseq::cli {

struct LabelerParamOptions {
  std::string config_path;             // --config: JSON, missing keys keep their defaults
  std::vector<std::string> overrides;  // --set key=value, applied after --config in order

  // Defaults, then --config, then each --set; validated. ConfigError / InputError name the key or file.
  labeler::LabelerParams params() const;
};

// Adds --config and --set to `command`, writing into `options` (which must outlive the parse).
void add_labeler_param_options(CLI::App& command, LabelerParamOptions& options);

}  // namespace actseq::cli
