#include "actseq/eval/label_scores.hpp"

#include <fmt/format.h>

#include <cmath>

#include "actseq/core/error.hpp"

namespace actseq::eval {

namespace {

std::size_t index(Action a) { return static_cast<std::size_t>(a); }

double fraction(std::uint64_t part, std::uint64_t whole) {
  return whole ? static_cast<double>(part) / static_cast<double>(whole) : 0.0;
}

}  // namespace

void StepScores::add(std::span<const Action> truth, std::span<const std::optional<Action>> predicted) {
  if (truth.size() != predicted.size())
    throw ConfigError(fmt::format("step scores: {} truth steps but {} labels", truth.size(), predicted.size()));
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (predicted[i])
      confusion.add(truth[i], *predicted[i]);
    else
      ++rejected[index(truth[i])];
  }
}

void StepScores::add_rejected(std::span<const Action> truth) {
  for (const Action a : truth) ++rejected[index(a)];
}

void StepScores::merge(const StepScores& other) {
  confusion.merge(other.confusion);
  for (std::size_t i = 0; i < rejected.size(); ++i) rejected[i] += other.rejected[i];
}

std::uint64_t StepScores::truth_steps() const {
  std::uint64_t n = confusion.total();
  for (auto r : rejected) n += r;
  return n;
}

double StepScores::accuracy() const {
  const std::uint64_t n = truth_steps();
  if (n == 0) return 0.0;
  return confusion.accuracy() * static_cast<double>(confusion.total()) / static_cast<double>(n);
}

std::optional<double> StepScores::precision(Action a) const { return confusion.precision(a); }

std::optional<double> StepScores::recall(Action a) const {
  const std::uint64_t truth = confusion.truth_count(a) + rejected[index(a)];
  if (truth == 0) return std::nullopt;
  return static_cast<double>(confusion.at(a, a)) / static_cast<double>(truth);
}

std::optional<double> StepScores::f1(Action a) const {
  const auto p = precision(a), r = recall(a);
  if (!p && !r) return std::nullopt;
  const double pv = p.value_or(0), rv = r.value_or(0);
  return pv + rv > 0 ? 2 * pv * rv / (pv + rv) : 0.0;
}

void UnitCounts::merge(const UnitCounts& o) {
  candidates += o.candidates;
  skipped += o.skipped;
  truth_unlabelable += o.truth_unlabelable;
  truth_labelable += o.truth_labelable;
  rejected += o.rejected;
  ordered_exact += o.ordered_exact;
  for (const auto& [k, v] : o.rejected_reasons) rejected_reasons[k] += v;
  for (const auto& [k, v] : o.skipped_reasons) skipped_reasons[k] += v;
}

double UnitCounts::ordered_exact_fraction() const { return fraction(ordered_exact, truth_labelable); }

double UnitCounts::rejected_fraction() const { return fraction(rejected, truth_labelable); }

void WindowErrorAnatomy::add(std::span<const Action> truth, std::span<const Action> predicted, bool ordered_exact) {
  if (truth.size() != predicted.size())
    throw ConfigError(fmt::format("error anatomy: {} truth steps but {} labels", truth.size(), predicted.size()));
  const std::size_t n = truth.size();
  bool cut_maneuver = false;
  for (const ActionRun& run : runs(truth)) {
    const bool cut_at_start = run.begin == 0, cut_at_end = run.end == n;
    if (run.action != Action::cruise && (cut_at_start || cut_at_end)) cut_maneuver = true;
    if (!data::is_lane_change(run.action)) continue;
    lane_change_steps += run.end - run.begin;
    for (std::size_t i = run.begin; i < run.end; ++i)
      if (predicted[i] != truth[i])
        ++(cut_at_start ? missed_in_changes_cut_at_start
                        : (cut_at_end ? missed_in_changes_cut_at_end : missed_in_complete_changes));
  }
  for (std::size_t i = 0; i < n; ++i)
    if (data::is_lane_change(predicted[i]) && predicted[i] != truth[i]) ++extra_lane_change_steps;
  if (!ordered_exact) {
    ++ordered_failures;
    if (cut_maneuver) ++ordered_failures_with_cut_maneuver;
  }
}

void WindowErrorAnatomy::merge(const WindowErrorAnatomy& o) {
  lane_change_steps += o.lane_change_steps;
  missed_in_changes_cut_at_start += o.missed_in_changes_cut_at_start;
  missed_in_changes_cut_at_end += o.missed_in_changes_cut_at_end;
  missed_in_complete_changes += o.missed_in_complete_changes;
  extra_lane_change_steps += o.extra_lane_change_steps;
  ordered_failures += o.ordered_failures;
  ordered_failures_with_cut_maneuver += o.ordered_failures_with_cut_maneuver;
}

TruthTimeline::TruthTimeline(std::string vehicle_id, std::span<const data::TrackSample> samples,
                             std::span<const Action> actions)
    : vehicle_id_(std::move(vehicle_id)) {
  if (samples.size() != actions.size())
    throw ConfigError(
        fmt::format("vehicle {}: {} truth samples but {} truth actions", vehicle_id_, samples.size(), actions.size()));
  for (std::size_t i = 0; i < samples.size(); ++i)
    action_by_ms_.emplace(std::llround(samples[i].t_s * 1000), actions[i]);
}

std::vector<Action> TruthTimeline::actions_at(std::span<const data::TrackSample> samples) const {
  std::vector<Action> out;
  out.reserve(samples.size());
  for (const auto& s : samples) {
    const auto it = action_by_ms_.find(std::llround(s.t_s * 1000));
    if (it == action_by_ms_.end())
      throw InternalError(fmt::format("vehicle {}: recorded t={} has no truth", vehicle_id_, s.t_s));
    out.push_back(it->second);
  }
  return out;
}

}  // namespace actseq::eval
