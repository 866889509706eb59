// What the two halves of `actseq dataset build` share: the common arguments, the progress line, and the hooks
// through which cmd_dataset_build_sumo.cpp (built only with the SUMO harness) adds --sumo's options and build.
#pragma once

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "actseq/core/io_paths.hpp"
#include "actseq/pipeline/build_report.hpp"
#include "labeler_options.hpp"

namespace actseq::cli {

struct SumoBuildArgs;  // cmd_dataset_build_sumo.cpp: --scenario, --samples, noise, --jobs, --work, ...

struct BuildArgs {
  std::string argoverse;
  bool sumo = false;
  std::string maps;
  std::string out;
  std::string agents = "focal";
  std::size_t files_per_unit = 1000;
  std::size_t stride_steps = 10;  // set by --stride, which only the SUMO half declares
  double radius_m = 50.0;
  LabelerParamOptions labeler;
  unsigned threads = 0;
  bool quiet = false;
  std::shared_ptr<SumoBuildArgs> sumo_args;  // null in a build without the SUMO harness
};

// The labeler, window and neighbour parameters of every sample, validated.
pipeline::SampleParams sample_params(const BuildArgs& args);

// One progress line on stderr at most once per second: done/total, rate, ETA (rewritten in place on a terminal).
class ProgressLine {
 public:
  ProgressLine(bool quiet, std::string unit) : quiet_(quiet), unit_(std::move(unit)), tty_(::isatty(2) == 1) {}
  ~ProgressLine() { finish(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void operator()(const pipeline::BuildProgress& p);
  void finish() {
    if (printed_ && tty_ && !quiet_) std::fputc('\n', stderr);
    printed_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_;
  std::string unit_;
  bool tty_;
  bool printed_ = false;
  std::string stage_;
  Clock::time_point last_{};
  std::optional<std::pair<Clock::time_point, std::uint64_t>> first_done_;
};

#ifdef ACTSEQ_HAVE_PIPELINE_SIM
// cmd_dataset_build_sumo.cpp. Each add_* declares its options where `dataset build --help` lists them.
std::shared_ptr<SumoBuildArgs> make_sumo_build_args();
// --scenario, --samples, --seed, --split, --duration, --stride, --cruise-keep, --no-mining and the noise options.
void add_sumo_sampling_options(CLI::App& build, BuildArgs& args);
void add_sumo_jobs_option(CLI::App& build, SumoBuildArgs& sumo);        // --jobs
void add_sumo_work_options(CLI::App& build, SumoBuildArgs& sumo);       // --work, --keep-work, --max-runs
void add_sumo_input_paths(IoPaths& paths, const SumoBuildArgs& sumo);   // --scenario files
void add_sumo_output_paths(IoPaths& paths, const SumoBuildArgs& sumo);  // --work folder
void build_sumo(const BuildArgs& args);                                 // after the paths are checked
#endif

}  // namespace actseq::cli
