// The paper's 5 s windows: the 10 Hz grid around t0, candidate windows of a track, resampling onto the grid.
//
// A window is `observed_steps` + `future_steps` steps of `step_s` (20 + 30 at 10 Hz): observed steps end at
// t0 (grid t0 - 1.9 s .. t0), future steps follow it (t0 + 0.1 s .. t0 + 3.0 s). t0 is always a sample time
// of the target track. Nothing here smooths: the pipeline runs the labeler's smoother over the observed raw
// samples only (`observed_part`) and passes the smoothed states to `assemble_sample`, which rejects any state
// after t0, so no future sample can reach a model input.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/sample.hpp"
#include "actseq/data/track.hpp"

namespace actseq::data {

struct WindowSpec {
  std::size_t observed_steps = 20;  // the paper: 2 s of history, t0 = observed step 19
  std::size_t future_steps = 30;    // the paper: 3 s horizon, 30 labels
  double step_s = 0.1;              // 10 Hz
  double max_gap_s = 0.3;           // a target gap longer than this skips the window (counted)
  // Recorded timestamps jitter by milliseconds: a grid time at most this far beyond the first or last sample
  // takes that sample's value instead of being absent.
  double edge_tolerance_s = 0.05;
  // Candidate windows of one track start every `stride_steps` steps (10 = one window per second of track).
  std::size_t stride_steps = 10;

  void validate() const;  // throws ConfigError
  std::size_t window_steps() const { return observed_steps + future_steps; }
  double observed_span_s() const { return static_cast<double>(observed_steps - 1) * step_s; }  // 1.9 s
  double future_span_s() const { return static_cast<double>(future_steps) * step_s; }          // 3.0 s
};

// Grid times: observed (t0 - 1.9 .. t0, `observed_steps` values) and future (t0 + 0.1 .. t0 + 3.0).
std::vector<double> observed_grid(const WindowSpec& spec, double t0_s);
std::vector<double> future_grid(const WindowSpec& spec, double t0_s);

// Raw samples of a track that belong to the window around t0: [t0 - 1.9 - tol, t0 + 3.0 + tol]. The labeler
// labels a window from these only ("each window is labeled on its own").
std::span<const TrackSample> window_samples(const Track& track, double t0_s, const WindowSpec& spec);
// The window's samples at or before t0 (1 microsecond tolerance): the only input the smoother may see.
std::span<const TrackSample> observed_part(const Track& track, double t0_s, const WindowSpec& spec);

// Why a candidate window of the target is skipped before labeling.
enum class WindowSkip { not_covered, gap };
// "target track does not cover the window", "gap over 0.3 s in the target track" (the spec's max gap).
std::string skip_reason(WindowSkip skip, const WindowSpec& spec);

// nullopt when the target track covers the whole window with no gap over max_gap_s.
std::optional<WindowSkip> check_target_window(const Track& target, double t0_s, const WindowSpec& spec);

// Candidate t0s of a track, in time order: sample times whose window lies within the track's time span (edge
// tolerance allowed), the first as early as possible, each next one the first sample time at least
// stride_steps * step_s after the previous (half a step of tolerance). Windows with gaps are included: the
// caller counts them with check_target_window. An Argoverse 5 s track has exactly one, at its 20th sample.
std::vector<double> candidate_t0s(const Track& track, const WindowSpec& spec);

// A smoothed state (the labeler's smoother output) of one agent at time t_s; city / network frame.
struct TimedState {
  double t_s = 0;
  double x_m = 0;
  double y_m = 0;
  double vx_mps = 0;
  double vy_mps = 0;
};

// Linear interpolation onto grid times (sorted). A grid time is present when it lies between two samples at
// most max_gap_s apart, or within edge_tolerance_s of the first or last sample (that sample's value is held).
// Samples must have strictly increasing times.
std::vector<std::optional<TimedState>> resample(std::span<const TimedState> states, std::span<const double> grid_s,
                                                const WindowSpec& spec);
std::vector<std::optional<TrackSample>> resample(std::span<const TrackSample> samples, std::span<const double> grid_s,
                                                 const WindowSpec& spec);

// Per-sample labels (at `times_s`, sorted) onto grid times: the label of the nearest sample (earlier on a tie).
// Empty input gives an empty result; otherwise one label per grid time.
std::vector<Action> labels_on_grid(std::span<const double> times_s, std::span<const Action> labels,
                                   std::span<const double> grid_s);

// One agent as the pipeline hands it over: its smoothed states over the observed part of the window only.
struct AgentObservation {
  std::string id;
  ObjectType type = ObjectType::others;
  std::vector<TimedState> observed_states;  // every t_s <= t0; smoothed from observed_part() samples only
};

// Everything one window contributes to a sample. The target's future enters only as outputs (labels and
// raw positions), never through `agents`.
struct WindowContent {
  std::string scene;
  std::string map_key;
  double t0_s = 0;
  std::vector<AgentObservation> agents;
  std::size_t target = 0;                           // index into agents
  std::vector<TrackSample> target_window_samples;   // raw, window_samples() of the target (for future positions)
  std::vector<Action> future_labels;                // one per future step
  std::optional<std::vector<Action>> truth_labels;  // simulator ground truth, one per future step
};

// Resamples each agent onto the observed grid, makes positions relative to the target's state at t0 and the
// target's raw positions on the future grid. Agents present at no observed step are dropped. Throws
// InputError naming the sample when an observed state lies after t0 (future in inputs), when the target is
// absent at an observed or future step, or when the result fails validate_sample.
Sample assemble_sample(const WindowContent& window, const WindowSpec& spec);
// The observed part of assemble_sample alone, for a prediction made before the future exists (online replay):
// agents, origin and target as assemble_sample makes them; no future labels or positions (so not a dataset
// sample: validate_sample would refuse it). The window's target_window_samples and labels are not read. Throws
// InputError for a state after t0 or a target absent at t0.
Sample assemble_inputs(const WindowContent& window, const WindowSpec& spec);

}  // namespace actseq::data
