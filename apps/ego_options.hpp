// The replay's ego-control options (issue #12, "closing the loop"): --ego-policy and the gap opening's parameters,
// added to `actseq replay`; the replay writes the ego's run beside its outputs.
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
  std::string oracle_reference;           // lane_changes.csv of a default-policy replay (oracle only)
  replay::OracleDegradation degradation;  // --oracle-delay / --oracle-miss / --oracle-false-alarms (oracle only)
};

void add_ego_options(CLI::App& command, EgoCliArgs& args);

// nullopt without --ego-policy. ConfigError for an unknown policy, an oracle without --oracle-reference (or a
// reference with another policy), parameters out of range; InputError for a broken reference file.
std::optional<replay::EgoRunOptions> ego_run_options(const EgoCliArgs& args);

// The ego run's line on stderr: its metrics, and where the replay wrote DIR/ego.json.
void print_ego_run(const replay::EgoRunReport& report, const std::filesystem::path& dir);

}  // namespace actseq::cli
