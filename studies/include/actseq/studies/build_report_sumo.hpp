// `actseq dataset build --sumo`'s build and reports: the SUMO build, then OUT/build_report.json and OUT/stats/.
#pragma once

#include "actseq/data/dataset_stats.hpp"
#include "actseq/pipeline/build_report.hpp"
#include "actseq/studies/dataset_build_sumo.hpp"

namespace actseq::studies {

struct SumoBuildSession {
  SumoBuildReport build;
  data::DatasetStats stats;
};

// build_sumo_dataset, then OUT/build_report.json (not when the folder already held this build: nothing was done)
// and OUT/stats/.
SumoBuildSession run_sumo_build(const SumoBuildOptions& options, const pipeline::BuildProgressCallback& progress = {});

}  // namespace actseq::studies
