// The replay's ego-control options (issue #12, "closing the loop"): --ego-policy and the gap opening's parameters,
// added to `actseq replay`; the ego's run is written beside the replay's outputs.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <optional>
#include <string>

#include "actseq/replay/ego_run.hpp"

namespace actseq::cli {

struct EgoCliArgs {
  std::string policy;  // empty: the replay does not control its ego
  replay::GapOpeningParams gap;
  std::string oracle_reference;  // lane_changes.csv of a default-policy replay (oracle only)
};

void add_ego_options(CLI::App& command, EgoCliArgs& args);

// nullopt without --ego-policy. ConfigError for an unknown policy, an oracle without --oracle-reference (or a
// reference with another policy), parameters out of range; InputError for a broken reference file.
std::optional<replay::EgoRunOptions> ego_run_options(const EgoCliArgs& args);

// Finishes the ego's run, writes DIR/ego.json, DIR/ego_series.csv, DIR/lane_changes.csv and prints one line.
void write_ego_run(replay::EgoRun&& run, const std::filesystem::path& dir, double run_end_s, bool quiet);

}  // namespace actseq::cli
