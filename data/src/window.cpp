#include "actseq/data/window.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "actseq/core/error.hpp"

namespace actseq::data {

namespace {

// Timestamps equal within this are the same instant (t0 is a sample time; grid arithmetic rounds).
constexpr double kSameTime_s = 1e-6;

double time_of(const TimedState& s) { return s.t_s; }
double time_of(const TrackSample& s) { return s.t_s; }

TimedState lerp(const TimedState& a, const TimedState& b, double t) {
  const double u = (t - a.t_s) / (b.t_s - a.t_s);
  return {t, a.x_m + u * (b.x_m - a.x_m), a.y_m + u * (b.y_m - a.y_m), a.vx_mps + u * (b.vx_mps - a.vx_mps),
          a.vy_mps + u * (b.vy_mps - a.vy_mps)};
}

TrackSample lerp(const TrackSample& a, const TrackSample& b, double t) {
  const double u = (t - a.t_s) / (b.t_s - a.t_s);
  return {t, a.x_m + u * (b.x_m - a.x_m), a.y_m + u * (b.y_m - a.y_m)};
}

template <typename T>
T at_time(T value, double t) {
  value.t_s = t;
  return value;
}

template <typename T>
std::vector<std::optional<T>> resample_impl(std::span<const T> samples, std::span<const double> grid_s,
                                            const WindowSpec& spec) {
  std::vector<std::optional<T>> out(grid_s.size());
  if (samples.empty()) return out;
  const double first = time_of(samples.front());
  const double last = time_of(samples.back());
  for (std::size_t k = 0; k < grid_s.size(); ++k) {
    const double t = grid_s[k];
    if (t < first) {
      if (first - t <= spec.edge_tolerance_s + kSameTime_s) out[k] = at_time(samples.front(), t);
      continue;
    }
    if (t > last) {
      if (t - last <= spec.edge_tolerance_s + kSameTime_s) out[k] = at_time(samples.back(), t);
      continue;
    }
    // First sample later than t; t >= first guarantees it is not the first one.
    const auto after =
        std::upper_bound(samples.begin(), samples.end(), t, [](double time, const T& s) { return time < time_of(s); });
    if (after == samples.end()) {  // t == last
      out[k] = at_time(samples.back(), t);
      continue;
    }
    const T& a = *(after - 1);
    const T& b = *after;
    if (std::abs(t - time_of(a)) <= kSameTime_s)
      out[k] = at_time(a, t);
    else if (time_of(b) - time_of(a) <= spec.max_gap_s + kSameTime_s)
      out[k] = lerp(a, b, t);
  }
  return out;
}

template <typename T>
void require_increasing(std::span<const T> samples) {
  for (std::size_t i = 1; i < samples.size(); ++i)
    if (!(time_of(samples[i]) > time_of(samples[i - 1])))
      throw InputError(fmt::format("resample: times must be strictly increasing (t={} after t={})", time_of(samples[i]),
                                   time_of(samples[i - 1])));
}

std::vector<double> grid(const WindowSpec& spec, double t0_s, long first_offset, std::size_t count) {
  std::vector<double> out(count);
  for (std::size_t k = 0; k < count; ++k)
    out[k] = t0_s + static_cast<double>(first_offset + static_cast<long>(k)) * spec.step_s;
  return out;
}

}  // namespace

void WindowSpec::validate() const {
  std::vector<std::string> problems;
  if (observed_steps < 1) problems.push_back("observed_steps must be >= 1");
  if (future_steps < 1) problems.push_back("future_steps must be >= 1");
  if (observed_steps > 1000 || future_steps > 1000) problems.push_back("observed/future steps must be <= 1000");
  if (!(std::isfinite(step_s) && step_s > 0)) problems.push_back("step_s must be > 0");
  if (!(std::isfinite(max_gap_s) && max_gap_s >= step_s)) problems.push_back("max_gap_s must be >= step_s");
  if (!(std::isfinite(edge_tolerance_s) && edge_tolerance_s >= 0 && edge_tolerance_s < step_s))
    problems.push_back("edge_tolerance_s must be in [0, step_s)");
  if (stride_steps < 1) problems.push_back("stride_steps must be >= 1");
  if (!problems.empty()) throw ConfigError("window: " + join_problems(problems));
}

std::vector<double> observed_grid(const WindowSpec& spec, double t0_s) {
  return grid(spec, t0_s, -static_cast<long>(spec.observed_steps - 1), spec.observed_steps);
}

std::vector<double> future_grid(const WindowSpec& spec, double t0_s) { return grid(spec, t0_s, 1, spec.future_steps); }

std::span<const TrackSample> window_samples(const Track& track, double t0_s, const WindowSpec& spec) {
  const double start = t0_s - spec.observed_span_s() - spec.edge_tolerance_s - kSameTime_s;
  const double end = t0_s + spec.future_span_s() + spec.edge_tolerance_s + kSameTime_s;
  const auto& s = track.samples;
  const auto begin =
      std::lower_bound(s.begin(), s.end(), start, [](const TrackSample& x, double t) { return x.t_s < t; });
  const auto stop = std::upper_bound(begin, s.end(), end, [](double t, const TrackSample& x) { return t < x.t_s; });
  return {begin, stop};
}

std::span<const TrackSample> observed_part(const Track& track, double t0_s, const WindowSpec& spec) {
  const std::span<const TrackSample> window = window_samples(track, t0_s, spec);
  const auto stop = std::upper_bound(window.begin(), window.end(), t0_s + kSameTime_s,
                                     [](double t, const TrackSample& x) { return t < x.t_s; });
  return window.first(static_cast<std::size_t>(stop - window.begin()));
}

std::string skip_reason(WindowSkip skip, const WindowSpec& spec) {
  switch (skip) {
    case WindowSkip::not_covered:
      return "target track does not cover the window";
    case WindowSkip::gap:
      return fmt::format("gap over {:g} s in the target track", spec.max_gap_s);
  }
  return "unknown";
}

std::optional<WindowSkip> check_target_window(const Track& target, double t0_s, const WindowSpec& spec) {
  const std::span<const TrackSample> samples = window_samples(target, t0_s, spec);
  const double start = t0_s - spec.observed_span_s();
  const double end = t0_s + spec.future_span_s();
  const double tolerance = spec.edge_tolerance_s + kSameTime_s;
  if (samples.empty() || samples.front().t_s > start + tolerance || samples.back().t_s < end - tolerance)
    return WindowSkip::not_covered;
  for (std::size_t i = 1; i < samples.size(); ++i)
    if (samples[i].t_s - samples[i - 1].t_s > spec.max_gap_s + kSameTime_s) return WindowSkip::gap;
  return std::nullopt;
}

std::vector<double> candidate_t0s(const Track& track, const WindowSpec& spec) {
  std::vector<double> out;
  if (track.samples.empty()) return out;
  const double first = track.samples.front().t_s;
  const double last = track.samples.back().t_s;
  const double tolerance = spec.edge_tolerance_s + kSameTime_s;
  const double stride_s = static_cast<double>(spec.stride_steps) * spec.step_s;
  for (const TrackSample& s : track.samples) {
    const bool fits =
        s.t_s - spec.observed_span_s() >= first - tolerance && s.t_s + spec.future_span_s() <= last + tolerance;
    const bool after_stride = out.empty() || s.t_s >= out.back() + stride_s - spec.step_s / 2;
    if (fits && after_stride) out.push_back(s.t_s);
  }
  return out;
}

std::vector<std::optional<TimedState>> resample(std::span<const TimedState> states, std::span<const double> grid_s,
                                                const WindowSpec& spec) {
  require_increasing(states);
  return resample_impl(states, grid_s, spec);
}

std::vector<std::optional<TrackSample>> resample(std::span<const TrackSample> samples, std::span<const double> grid_s,
                                                 const WindowSpec& spec) {
  require_increasing(samples);
  return resample_impl(samples, grid_s, spec);
}

std::vector<Action> labels_on_grid(std::span<const double> times_s, std::span<const Action> labels,
                                   std::span<const double> grid_s) {
  if (times_s.size() != labels.size())
    throw InputError(fmt::format("labels_on_grid: {} times but {} labels", times_s.size(), labels.size()));
  std::vector<Action> out;
  if (times_s.empty()) return out;
  out.reserve(grid_s.size());
  for (double t : grid_s) {
    const auto after = std::lower_bound(times_s.begin(), times_s.end(), t);
    std::size_t i = static_cast<std::size_t>(after - times_s.begin());
    if (i == times_s.size())
      i = times_s.size() - 1;
    else if (i > 0 && t - times_s[i - 1] <= times_s[i] - t)
      i = i - 1;
    out.push_back(labels[i]);
  }
  return out;
}

Sample assemble_inputs(const WindowContent& window, const WindowSpec& spec) {
  spec.validate();
  Sample sample;
  sample.scene = window.scene;
  sample.map_key = window.map_key;
  sample.t0_s = window.t0_s;
  if (window.target >= window.agents.size())
    throw InputError(fmt::format("sample {}@{:.3f}: target index {} out of range ({} agents)", window.scene,
                                 window.t0_s, window.target, window.agents.size()));
  sample.target_id = window.agents[window.target].id;
  const std::string id = sample_id(sample);

  const std::vector<double> observed_times = observed_grid(spec, window.t0_s);
  std::vector<std::vector<std::optional<TimedState>>> resampled;
  resampled.reserve(window.agents.size());
  for (const AgentObservation& agent : window.agents) {
    for (const TimedState& state : agent.observed_states)
      if (state.t_s > window.t0_s + kSameTime_s)
        throw InputError(fmt::format("sample {}: agent '{}' has a state at t={:.3f} after t0 (future in inputs)", id,
                                     agent.id, state.t_s));
    resampled.push_back(resample(agent.observed_states, observed_times, spec));
  }

  const std::optional<TimedState>& target_now = resampled[window.target].back();
  if (!target_now) throw InputError(fmt::format("sample {}: target absent at t0", id));
  sample.origin_x_m = target_now->x_m;
  sample.origin_y_m = target_now->y_m;
  for (std::size_t a = 0; a < window.agents.size(); ++a) {
    AgentHistory history;
    history.id = window.agents[a].id;
    history.type = window.agents[a].type;
    history.observed.resize(observed_times.size());
    bool present = false;
    for (std::size_t k = 0; k < observed_times.size(); ++k) {
      const std::optional<TimedState>& s = resampled[a][k];
      if (!s) continue;
      present = true;
      history.observed[k] =
          AgentState{static_cast<float>(s->x_m - sample.origin_x_m), static_cast<float>(s->y_m - sample.origin_y_m),
                     static_cast<float>(s->vx_mps), static_cast<float>(s->vy_mps)};
    }
    if (!present) continue;  // nothing to draw: not in any input frame
    if (a == window.target) sample.target = static_cast<std::uint32_t>(sample.agents.size());
    sample.agents.push_back(std::move(history));
  }

  return sample;
}

Sample assemble_sample(const WindowContent& window, const WindowSpec& spec) {
  Sample sample = assemble_inputs(window, spec);
  const std::string id = sample_id(sample);
  const std::vector<std::optional<TrackSample>> future =
      resample(window.target_window_samples, future_grid(spec, window.t0_s), spec);
  for (std::size_t k = 0; k < future.size(); ++k) {
    if (!future[k]) throw InputError(fmt::format("sample {}: target absent at future step {}", id, k));
    sample.future_positions.push_back({static_cast<float>(future[k]->x_m - sample.origin_x_m),
                                       static_cast<float>(future[k]->y_m - sample.origin_y_m)});
  }
  sample.future_labels = window.future_labels;
  sample.truth_labels = window.truth_labels;
  validate_sample(sample, spec.observed_steps, spec.future_steps);
  return sample;
}

}  // namespace actseq::data
