#include "actseq/pipeline/dataset_build.hpp"

#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <variant>

#include "actseq/core/error.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/labeler/smoother.hpp"

namespace actseq::pipeline {

using data::Action;

void SampleParams::validate() const {
  window.validate();
  labeler.validate();
  if (!(std::isfinite(neighbour_radius_m) && neighbour_radius_m >= 0))
    throw ConfigError(fmt::format("neighbour radius {} m is not a distance >= 0", neighbour_radius_m));
}

void MiningRule::validate() const {
  if (!(cruise_keep_fraction >= 0 && cruise_keep_fraction <= 1))
    throw ConfigError(fmt::format("mining: cruise keep fraction {} is not in [0, 1]", cruise_keep_fraction));
}

bool MiningRule::keeps(bool has_maneuver, std::string_view scene, std::string_view target, double t0_s) const {
  if (!enabled || has_maneuver) return true;
  // A hash, not a random stream: the decision for a window is the same in any order and after any resume.
  data::Fnv1a64 hash;
  hash.update(fmt::format("mining|{}|{}|{}|{}", seed, scene, target, std::llround(t0_s * 1000)));
  const double u = static_cast<double>(hash.value() >> 11) * 0x1.0p-53;  // uniform in [0, 1)
  return u < cruise_keep_fraction;
}

void SplitPattern::validate() const {
  if (train == 0) throw ConfigError("split pattern: at least one train run per cycle");
  if (cycle() > 1000) throw ConfigError("split pattern: at most 1000 runs per cycle");
}

std::string SplitPattern::split_of_run(std::uint64_t run) const {
  const std::uint64_t k = run % cycle();
  return k < train ? "train" : k < train + val ? "val" : "test";
}

void add_labels(ActionCounts& counts, std::span<const Action> labels) {
  for (const Action a : labels) ++counts[static_cast<std::size_t>(a)];
}

WindowSampler::WindowSampler(const map::LaneGraph& graph, const data::Scene& scene, std::string scene_name,
                             std::string map_key, const SampleParams& params)
    : graph_(graph), scene_(scene), scene_name_(std::move(scene_name)), map_key_(std::move(map_key)), params_(params) {
  params_.validate();
  spans_.reserve(scene_.tracks.size());
  for (const data::Track& track : scene_.tracks)
    spans_.push_back(track.samples.empty() ? Span{1, 0} : Span{track.samples.front().t_s, track.samples.back().t_s});
}

std::vector<double> WindowSampler::candidates(std::size_t target) const {
  return data::candidate_t0s(scene_.tracks.at(target), params_.window);
}

LabeledWindow WindowSampler::label(std::size_t target, double t0_s) const {
  LabeledWindow out;
  out.target = target;
  out.t0_s = t0_s;
  const data::Track& track = scene_.tracks.at(target);
  if (const auto skip = data::check_target_window(track, t0_s, params_.window)) {
    out.excluded = data::skip_reason(*skip, params_.window);
    return out;
  }
  const std::span<const data::TrackSample> samples = data::window_samples(track, t0_s, params_.window);
  const data::Track window{track.id, track.type, {samples.begin(), samples.end()}};
  const labeler::TrackLabels labels = labeler::label_track(graph_, window, params_.labeler);
  if (!labels.labelable) {
    out.excluded = std::string(labeler::to_string(*labels.reason));
    return out;
  }
  if (!labeler::every_step_labelled(labels)) {  // a window cut at the map's edge (track.label_on_map_part)
    out.excluded = "off the map (cut)";         // a sample's 30 future labels need every step
    return out;
  }
  std::vector<double> times;
  std::vector<Action> actions;
  times.reserve(samples.size());
  actions.reserve(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    times.push_back(samples[k].t_s);
    actions.push_back(*labels.steps[k].action);
    if (actions.back() != Action::cruise) out.has_maneuver = true;
  }
  out.future_labels = data::labels_on_grid(times, actions, data::future_grid(params_.window, t0_s));
  return out;
}

namespace {

std::vector<data::TimedState> smoothed_observed(std::span<const data::TrackSample> observed,
                                                const labeler::SmootherParams& params, labeler::SmoothingMode mode) {
  // Over the observed part only: the paper's causal inputs (nothing after t0 is in the span).
  const std::vector<labeler::KinematicState> states = labeler::smooth_track(observed, params, mode);
  std::vector<data::TimedState> out;
  out.reserve(states.size());
  for (const auto& s : states) out.push_back({s.t_s, s.position.x(), s.position.y(), s.velocity.x(), s.velocity.y()});
  return out;
}

}  // namespace

data::WindowContent WindowSampler::observed_content(std::size_t target_index, double t0) const {
  const data::WindowSpec& spec = params_.window;
  const data::Track& target = scene_.tracks.at(target_index);
  const std::span<const data::TrackSample> target_observed = data::observed_part(target, t0, spec);
  if (target_observed.empty())
    throw InternalError(
        fmt::format("window of {} in {}: no sample at or before t0 = {:.3f} s", target.id, scene_name_, t0));
  const data::TrackSample& anchor = target_observed.back();
  const double radius2 = params_.neighbour_radius_m * params_.neighbour_radius_m;
  // Observed interval with the grid's edge tolerance: a track outside it has no observed sample.
  const double begin_s = t0 - spec.observed_span_s() - spec.edge_tolerance_s - 1e-6;
  const double end_s = t0 + 1e-6;

  data::WindowContent content;
  content.scene = scene_name_;
  content.map_key = map_key_;
  content.t0_s = t0;
  for (std::size_t i = 0; i < scene_.tracks.size(); ++i) {
    const data::Track& track = scene_.tracks[i];
    std::span<const data::TrackSample> observed;
    if (i == target_index) {
      observed = target_observed;
      content.target = content.agents.size();
    } else {
      if (spans_[i].last_s < begin_s || spans_[i].first_s > end_s) continue;
      observed = data::observed_part(track, t0, spec);
      if (observed.empty()) continue;
      if (radius2 > 0 && std::none_of(observed.begin(), observed.end(), [&](const data::TrackSample& s) {
            const double dx = s.x_m - anchor.x_m, dy = s.y_m - anchor.y_m;
            return dx * dx + dy * dy <= radius2;
          }))
        continue;
    }
    content.agents.push_back(
        {track.id, track.type, smoothed_observed(observed, params_.labeler.smoother, params_.input_smoothing)});
  }
  return content;
}

data::Sample WindowSampler::assemble(const LabeledWindow& window,
                                     std::optional<std::vector<Action>> truth_labels) const {
  if (window.excluded) throw InternalError("assemble: window of " + scene_name_ + " is excluded: " + *window.excluded);
  const data::Track& target = scene_.tracks.at(window.target);
  data::WindowContent content = observed_content(window.target, window.t0_s);
  const double t0 = window.t0_s;
  const data::WindowSpec& spec = params_.window;
  const std::span<const data::TrackSample> raw = data::window_samples(target, t0, spec);
  content.target_window_samples.assign(raw.begin(), raw.end());
  content.future_labels = window.future_labels;
  content.truth_labels = std::move(truth_labels);
  return data::assemble_sample(content, spec);
}

std::uint64_t add_scene_samples(data::UnitWriter& shard, const WindowSampler& sampler, const data::Scene& scene,
                                labeler::AgentSelection agents, const data::WindowSpec& window, unsigned threads) {
  std::vector<std::size_t> targets;
  if (agents == labeler::AgentSelection::focal) {
    if (const auto focal = scene.focal())
      targets.push_back(focal->value());
    else
      shard.add_excluded("no AGENT track");
  } else {
    for (std::size_t i = 0; i < scene.tracks.size(); ++i) targets.push_back(i);
  }
  // Each target's windows in t0 order: a sample, or the reason the window is none.
  using Outcome = std::variant<data::Sample, std::string>;
  const auto per_target = parallel_transform<std::vector<Outcome>>(targets.size(), threads, [&](std::size_t i) {
    std::vector<Outcome> outcomes;
    const std::vector<double> t0s = sampler.candidates(targets[i]);
    // The focal agent is the sequence: one too short to hold a window is counted, never dropped silently.
    if (t0s.empty() && agents == labeler::AgentSelection::focal)
      outcomes.emplace_back(data::skip_reason(data::WindowSkip::not_covered, window));
    for (const double t0 : t0s) {
      const LabeledWindow labeled = sampler.label(targets[i], t0);
      if (labeled.excluded)
        outcomes.emplace_back(*labeled.excluded);
      else
        outcomes.emplace_back(sampler.assemble(labeled, std::nullopt));
    }
    return outcomes;
  });
  std::uint64_t samples = 0;
  for (const std::vector<Outcome>& outcomes : per_target)
    for (const Outcome& outcome : outcomes) {
      if (const auto* reason = std::get_if<std::string>(&outcome)) {
        shard.add_excluded(*reason);
      } else {
        shard.add(std::get<data::Sample>(outcome));
        ++samples;
      }
    }
  return samples;
}

bool input_file_order(const std::filesystem::path& a, const std::filesystem::path& b) {
  const auto number = [](const std::filesystem::path& p) -> std::optional<std::uint64_t> {
    const std::string stem = p.stem().string();
    std::uint64_t value = 0;
    const auto [end, ec] = std::from_chars(stem.data(), stem.data() + stem.size(), value);
    if (ec != std::errc() || end != stem.data() + stem.size()) return std::nullopt;
    return value;
  };
  const auto na = number(a), nb = number(b);
  if (na && nb && *na != *nb) return *na < *nb;
  if (na.has_value() != nb.has_value()) return na.has_value();
  return a.filename().string() < b.filename().string();
}

PeakMemory peak_memory() {
  PeakMemory out;
  rusage usage{};
  if (::getrusage(RUSAGE_SELF, &usage) == 0) out.self_mib = static_cast<double>(usage.ru_maxrss) / 1024.0;
  if (::getrusage(RUSAGE_CHILDREN, &usage) == 0) out.children_mib = static_cast<double>(usage.ru_maxrss) / 1024.0;
  return out;
}

}  // namespace actseq::pipeline
