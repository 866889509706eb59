// What `actseq dataset build` leaves beside a dataset: OUT/build_report.json (time, peak memory and machine load of
// the session: not part of the dataset's hash) and OUT/stats/ (Table I of the dataset as it now stands).
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "actseq/data/dataset_stats.hpp"
#include "actseq/pipeline/dataset_build.hpp"
#include "actseq/pipeline/dataset_build_argoverse.hpp"

namespace actseq::pipeline {

// The machine's 1, 5 and 15 minute load averages (getloadavg; zeros where unknown).
using LoadAverage = std::array<double, 3>;
LoadAverage load_average();

// OUT/build_report.json: `fields` (what the build did) plus the peak memory of this process and of its largest
// child, the load average at the start (given) and at the end, and the number of cores. Written atomically.
void write_build_report(const std::filesystem::path& out, nlohmann::json fields, const LoadAverage& load_at_start);

// Reads the dataset at `out` and writes its statistics to OUT/stats/; returns them.
data::DatasetStats write_dataset_stats(const std::filesystem::path& out);

// Takes the folder lock of `out` (ConfigError "... is being built by pid N" while another build holds it: nothing is
// touched then) and runs `build`, which writes the dataset at `out`, under it. When `build` throws, `out` was made by
// this call and holds no shard, it is emptied while still locked and then removed: a failed first attempt leaves no
// folder, so the corrected rerun starts clean.
void build_or_leave_nothing(const std::filesystem::path& out, const std::function<void()>& build);

struct ArgoverseBuildSession {
  ArgoverseBuildReport build;
  data::DatasetStats stats;
};

// build_argoverse_dataset, then OUT/build_report.json and OUT/stats/.
ArgoverseBuildSession run_argoverse_build(const ArgoverseBuildOptions& options,
                                          const BuildProgressCallback& progress = {});

}  // namespace actseq::pipeline
