// What every dataset build (Argoverse layout, track CSV files, SUMO) shares: one candidate 5 s window -> a
// labeled Sample or the reason it is not one, the SUMO mining rule, the split pattern, and the progress report.
//
// Per window (DESIGN.md "Samples"): check_target_window (gaps, coverage) -> the labeler on the window's own raw
// samples (observed + future: "each window is labeled on its own") -> labels onto the future grid -> the
// smoother over the observed part of every agent (target and others, nothing after t0) -> assemble_sample.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/data/sample.hpp"
#include "actseq/data/shard.hpp"
#include "actseq/data/track.hpp"
#include "actseq/data/window.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/labeler/smoother.hpp"
#include "actseq/map/lane_graph.hpp"

namespace actseq::pipeline {

struct SampleParams {
  data::WindowSpec window;
  labeler::LabelerParams labeler;
  // Other agents kept in a sample: those with an observed raw sample within this distance of the target's last
  // observed raw position. The predictor's 50 x 50 m raster around the target reaches 35.4 m at its corners, so
  // 50 m loses nothing it could draw. 0 keeps every agent of the scene.
  double neighbour_radius_m = 50.0;
  // How the observed states are smoothed, each agent over its samples at or before t0 only: the labeler's
  // smoother with its backward pass over the observed 2 s (the datasets, the paper), or its forward filter alone
  // (each state from its own and earlier samples: what a tracker gives online; replay --input-smoothing forward).
  labeler::SmoothingMode input_smoothing = labeler::SmoothingMode::bidirectional;

  void validate() const;  // throws ConfigError
};

// The SUMO mining rule, in the spirit of Argoverse (which kept "interesting" sequences): a labelable window whose
// labels (all its steps, observed and future) contain a turn or a lane change is always kept; a window of pure
// cruise is kept with probability `cruise_keep_fraction`, decided by a hash of (seed, scene, target, t0), so the
// choice does not depend on scheduling. Mined-out windows are not "unlabelable": they are reported apart.
struct MiningRule {
  bool enabled = true;
  double cruise_keep_fraction = 0.25;
  std::uint64_t seed = 1;

  void validate() const;  // throws ConfigError
  bool keeps(bool has_maneuver, std::string_view scene, std::string_view target, double t0_s) const;
};

// How a build splits its units (SUMO runs, track files) in unit order: `train`, then `val`, then `test` of every
// repeating cycle (8,1,1: 0-7 train, 8 val, 9 test, 10-17 train, ...), so every scene is in one split only.
struct SplitPattern {
  std::uint32_t train = 8;
  std::uint32_t val = 1;
  std::uint32_t test = 1;

  void validate() const;  // train >= 1, at most 1000 per cycle
  std::uint32_t cycle() const { return train + val + test; }
  std::string split_of_run(std::uint64_t run) const;  // "train", "val" or "test" of run (or file) number `run`
};

// One candidate window after labeling.
struct LabeledWindow {
  std::size_t target = 0;  // track index in the scene
  double t0_s = 0;
  std::optional<std::string> excluded;      // data::skip_reason or labeler::to_string(reason)
  std::vector<data::Action> future_labels;  // labeler's labels on the future grid (when not excluded)
  bool has_maneuver = false;                // a turn or lane change anywhere in the window's labels
};

// Labels windows of one scene and turns them into samples. Holds references: graph and scene must outlive it.
class WindowSampler {
 public:
  WindowSampler(const map::LaneGraph& graph, const data::Scene& scene, std::string scene_name, std::string map_key,
                const SampleParams& params);

  // Candidate t0s of a track (data::candidate_t0s with the window's stride).
  std::vector<double> candidates(std::size_t target) const;
  // Coverage / gap check, then the labeler on the window's raw samples. Never throws on bad samples.
  LabeledWindow label(std::size_t target, double t0_s) const;
  // The sample of a labelable window: states smoothed over the observed part only, neighbours by radius.
  data::Sample assemble(const LabeledWindow& window, std::optional<std::vector<data::Action>> truth_labels) const;
  // The model's side of a window of `target` at t0 (a sample time of it): the target and the agents within the
  // neighbour radius, each smoothed over its observed part only; no future, no labels. What `assemble` feeds to
  // data::assemble_sample, and online replay to data::assemble_inputs (the same inputs a dataset sample has).
  data::WindowContent observed_content(std::size_t target, double t0_s) const;

  const std::string& scene_name() const { return scene_name_; }

 private:
  const map::LaneGraph& graph_;
  const data::Scene& scene_;
  std::string scene_name_;
  std::string map_key_;
  SampleParams params_;
  struct Span {
    double first_s = 0;
    double last_s = 0;
  };
  std::vector<Span> spans_;  // per track, for a cheap overlap test before any search
};

// The samples of one scene into `shard`, targets in track order: every track (AgentSelection::all) or the AGENT
// only (focal: a scene without one is counted as "no AGENT track", an AGENT too short for any window as not
// covered, never dropped silently); every candidate window labeled by `sampler`, the unlabelable ones counted by
// reason. Targets are labeled on `threads` threads (0: all cores); the shard is the same for any count. Returns the
// samples written. The builds from Argoverse files and from track CSV files share it.
std::uint64_t add_scene_samples(data::UnitWriter& shard, const WindowSampler& sampler, const data::Scene& scene,
                                labeler::AgentSelection agents, const data::WindowSpec& window, unsigned threads = 1);

// The order in which a build takes its input files: numeric names by value (Argoverse files are 1.csv ..
// 205942.csv, so 2.csv comes before 10.csv), then any other name by text.
bool input_file_order(const std::filesystem::path& a, const std::filesystem::path& b);

// Future-step counts per action (data::all_actions order), for label shares.
using ActionCounts = std::array<std::uint64_t, data::action_count>;
void add_labels(ActionCounts& counts, std::span<const data::Action> labels);

// Progress of a build: `done` of `total` items (files or simulation runs) in this session.
struct BuildProgress {
  std::string stage;  // "label", "simulate", "finalize"
  std::uint64_t done = 0;
  std::uint64_t total = 0;
  std::uint64_t samples = 0;  // samples written in this session so far
};
using BuildProgressCallback = std::function<void(const BuildProgress&)>;

// Peak resident memory of this process and of its largest waited-for child (getrusage), in MiB.
struct PeakMemory {
  double self_mib = 0;
  double children_mib = 0;
};
PeakMemory peak_memory();

}  // namespace actseq::pipeline
