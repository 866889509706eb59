// Driver behaviour in the lane frame: per-track wander and corner-cut offsets along the truth lane's normal,
// smoothed over time, then the recorded span cut out of the track.
#include "actseq/sim/driver_behaviour.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"
#include "actseq/sim/ground_truth.hpp"
#include "driver_behaviour_model.hpp"
#include "random_streams.hpp"

namespace actseq::sim {

namespace {

using detail::CornerCuts;
using detail::cut_stream;
using detail::time_tolerance_s;
using detail::Wander;

struct RecordedSpan {
  double begin_s = 0;
  double end_s = 0;
};

// The part of the track a detector sees, as sample times. All four numbers are drawn whatever the probabilities,
// so the stream does not shift when they change.
RecordedSpan draw_span(const DriverBehaviourParams& p, std::uint64_t seed, const data::Track& track) {
  std::mt19937_64 rng(detail::driver_stream_seed(seed, track.id, cut_stream));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double start_draw = unit(rng), start_at = unit(rng), end_draw = unit(rng), end_at = unit(rng);
  const double first_s = track.samples.front().t_s, last_s = track.samples.back().t_s;
  RecordedSpan span{first_s, last_s};
  if (last_s - first_s < p.min_recorded_s) return span;  // too short to cut
  // The first sample at or after t (t <= last_s): spans are whole samples, so min_recorded_s holds between them.
  const auto sample_at_or_after = [&](double t_s) {
    for (const data::TrackSample& s : track.samples)
      if (s.t_s >= t_s - time_tolerance_s) return s.t_s;
    return last_s;
  };
  if (start_draw < p.cut_start_probability)
    span.begin_s = sample_at_or_after(first_s + start_at * (last_s - first_s - p.min_recorded_s));
  if (end_draw < p.cut_end_probability && last_s - span.begin_s >= p.min_recorded_s)
    span.end_s =
        sample_at_or_after(span.begin_s + p.min_recorded_s + end_at * (last_s - span.begin_s - p.min_recorded_s));
  return span;
}

data::Track drive(const data::Track& clean, const TrackLanes& lanes, const map::LaneGraph& graph,
                  const DriverBehaviourParams& p, std::uint64_t seed, CornerCuts& corners,
                  DriverBehaviourReport& report) {
  const std::size_t n = clean.samples.size();
  const Wander wander = detail::draw_wander(p, seed, clean.id);
  const double corner_fraction = detail::draw_corner_cut_fraction(p, seed, clean.id);

  // The offset of each sample along its truth lane's normal (left of travel), as a vector.
  std::vector<geometry::Point> offset(n, geometry::Point::Zero());
  double odometer_m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const data::TrackSample& s = clean.samples[i];
    if (i > 0) odometer_m += std::hypot(s.x_m - clean.samples[i - 1].x_m, s.y_m - clean.samples[i - 1].y_m);
    if (!lanes[i]) continue;  // a lane the map lacks: no frame (such vehicles are not labelable)
    const geometry::Projection on_lane = graph.project(*lanes[i], {s.x_m, s.y_m});
    const geometry::Point normal(-std::sin(on_lane.heading_rad), std::cos(on_lane.heading_rad));
    const double lateral_m =
        wander.at(odometer_m) + corners.pull_m(*lanes[i], on_lane.s_m, corner_fraction, p.corner_cut_max_m);
    offset[i] = lateral_m * normal;
  }

  // Moving average over time (two pointers over increasing timestamps): no jump where the frame changes.
  const double half_s = 0.5 * p.smoothing_s + time_tolerance_s;
  data::Track out;
  out.id = clean.id;
  out.type = clean.type;
  const RecordedSpan span = draw_span(p, seed, clean);
  geometry::Point sum = geometry::Point::Zero();
  std::size_t lo = 0, hi = 0;
  bool cut_at_start = false, cut_at_end = false;
  for (std::size_t i = 0; i < n; ++i) {
    const data::TrackSample& s = clean.samples[i];
    while (hi < n && clean.samples[hi].t_s <= s.t_s + half_s) sum += offset[hi++];
    while (clean.samples[lo].t_s < s.t_s - half_s) sum -= offset[lo++];
    if (s.t_s < span.begin_s - time_tolerance_s || s.t_s > span.end_s + time_tolerance_s) {
      ++report.samples_cut;
      (s.t_s < span.begin_s ? cut_at_start : cut_at_end) = true;
      continue;
    }
    const geometry::Point mean = sum / static_cast<double>(hi - lo);
    out.samples.push_back({s.t_s, s.x_m + mean.x(), s.y_m + mean.y()});
  }
  report.tracks_cut_at_start += cut_at_start;
  report.tracks_cut_at_end += cut_at_end;
  return out;
}

// The numeric parameters by name (the member names, as scenarios/README.md lists them).
struct NumericParam {
  std::string_view key;
  double DriverBehaviourParams::*member;
};
constexpr std::array<NumericParam, 11> numeric_params{{
    {"wander_amplitude_min_m", &DriverBehaviourParams::wander_amplitude_min_m},
    {"wander_amplitude_max_m", &DriverBehaviourParams::wander_amplitude_max_m},
    {"wander_wavelength_min_m", &DriverBehaviourParams::wander_wavelength_min_m},
    {"wander_wavelength_max_m", &DriverBehaviourParams::wander_wavelength_max_m},
    {"corner_cut_fraction_min", &DriverBehaviourParams::corner_cut_fraction_min},
    {"corner_cut_fraction_max", &DriverBehaviourParams::corner_cut_fraction_max},
    {"corner_cut_max_m", &DriverBehaviourParams::corner_cut_max_m},
    {"cut_start_probability", &DriverBehaviourParams::cut_start_probability},
    {"cut_end_probability", &DriverBehaviourParams::cut_end_probability},
    {"min_recorded_s", &DriverBehaviourParams::min_recorded_s},
    {"smoothing_s", &DriverBehaviourParams::smoothing_s},
}};

[[noreturn]] void unknown_key(std::string_view key) {
  std::string known = "enabled";
  for (const NumericParam& p : numeric_params) known += fmt::format(", {}", p.key);
  throw ConfigError(fmt::format("driver behaviour: unknown parameter '{}' (known: {})", key, known));
}

}  // namespace

void set_driver_behaviour_param(DriverBehaviourParams& params, std::string_view key, double value) {
  if (key == "enabled") throw ConfigError("driver behaviour: 'enabled' takes true or false, not a number");
  for (const NumericParam& p : numeric_params) {
    if (p.key != key) continue;
    params.*p.member = value;
    return;
  }
  unknown_key(key);
}

void set_driver_behaviour_param(DriverBehaviourParams& params, std::string_view key, bool value) {
  if (key != "enabled") {
    for (const NumericParam& p : numeric_params)
      if (p.key == key) throw ConfigError(fmt::format("driver behaviour: '{}' takes a number, not true/false", key));
    unknown_key(key);
  }
  params.enabled = value;
}

void apply_driver_behaviour_override(DriverBehaviourParams& params, std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos)
    throw ConfigError(fmt::format("driver behaviour: '{}' is not key=value", assignment));
  const std::string_view key = trim(assignment.substr(0, eq));
  const std::string_view text = trim(assignment.substr(eq + 1));
  if (key == "enabled") {
    if (text != "true" && text != "false")
      throw ConfigError(fmt::format("driver behaviour: enabled must be true or false, got '{}'", text));
    set_driver_behaviour_param(params, key, text == "true");
    return;
  }
  const std::optional<double> value = parse_finite_double(text);
  if (!value) {
    set_driver_behaviour_param(params, key, 0.0);  // an unknown key is reported first
    throw ConfigError(fmt::format("driver behaviour: {} must be a number, got '{}'", key, text));
  }
  set_driver_behaviour_param(params, key, *value);
}

void DriverBehaviourParams::validate() const {
  const auto check = [](bool ok, const char* name, double value, const char* range) {
    if (!ok || !std::isfinite(value))
      throw ConfigError(fmt::format("driver behaviour {} must be {}, got {}", name, range, value));
  };
  check(wander_amplitude_min_m >= 0, "wander_amplitude_min_m", wander_amplitude_min_m, "in [0, 2] m");
  check(wander_amplitude_max_m >= wander_amplitude_min_m && wander_amplitude_max_m <= 2, "wander_amplitude_max_m",
        wander_amplitude_max_m, "in [wander_amplitude_min_m, 2] m");
  check(wander_wavelength_min_m >= 10, "wander_wavelength_min_m", wander_wavelength_min_m, "in [10, 10000] m");
  check(wander_wavelength_max_m >= wander_wavelength_min_m && wander_wavelength_max_m <= 10000,
        "wander_wavelength_max_m", wander_wavelength_max_m, "in [wander_wavelength_min_m, 10000] m");
  check(corner_cut_fraction_min >= 0, "corner_cut_fraction_min", corner_cut_fraction_min, "in [0, 1]");
  check(corner_cut_fraction_max >= corner_cut_fraction_min && corner_cut_fraction_max <= 1, "corner_cut_fraction_max",
        corner_cut_fraction_max, "in [corner_cut_fraction_min, 1]");
  check(corner_cut_max_m >= 0 && corner_cut_max_m <= 5, "corner_cut_max_m", corner_cut_max_m, "in [0, 5] m");
  check(cut_start_probability >= 0 && cut_start_probability <= 1, "cut_start_probability", cut_start_probability,
        "in [0, 1]");
  check(cut_end_probability >= 0 && cut_end_probability <= 1, "cut_end_probability", cut_end_probability, "in [0, 1]");
  check(min_recorded_s >= 0.1 && min_recorded_s <= 3600, "min_recorded_s", min_recorded_s, "in [0.1, 3600] s");
  check(smoothing_s >= 0 && smoothing_s <= 10, "smoothing_s", smoothing_s, "in [0, 10] s");
}

double sagitta_m(const map::Lane& lane) {
  const geometry::Point& a = lane.centerline.front();
  const geometry::Point chord = lane.centerline.back() - a;
  const double chord_m = chord.norm();
  double largest = 0;
  for (const geometry::Point& p : lane.centerline) {
    const geometry::Point rel = p - a;
    // A closed loop has no chord: use the distance from its start.
    const double d = chord_m > 1e-9 ? std::abs(chord.x() * rel.y() - chord.y() * rel.x()) / chord_m : rel.norm();
    largest = std::max(largest, d);
  }
  return largest;
}

data::Scene apply_driver_behaviour(const data::Scene& clean, const std::vector<TrackLanes>& lanes,
                                   const map::LaneGraph& graph, const DriverBehaviourParams& params, std::uint64_t seed,
                                   DriverBehaviourReport* report) {
  params.validate();
  if (report) *report = {};
  if (!params.enabled) return clean;
  if (lanes.size() != clean.tracks.size())
    throw InternalError(
        fmt::format("driver behaviour: {} lane lists for {} tracks", lanes.size(), clean.tracks.size()));
  DriverBehaviourReport counts;
  CornerCuts corners(graph);
  data::Scene out;
  out.source = clean.source;
  out.city = clean.city;
  out.tracks.reserve(clean.tracks.size());
  for (std::size_t k = 0; k < clean.tracks.size(); ++k) {
    const data::Track& track = clean.tracks[k];
    if (lanes[k].size() != track.samples.size())
      throw InternalError(fmt::format("driver behaviour: track {} has {} samples but {} lanes", track.id,
                                      track.samples.size(), lanes[k].size()));
    for (const auto& lane : lanes[k])
      if (lane && lane->value() >= graph.size())
        throw InternalError(fmt::format("driver behaviour: track {} names lane index {} of a {}-lane graph", track.id,
                                        lane->value(), graph.size()));
    if (track.samples.empty()) {
      out.tracks.push_back(track);
      continue;
    }
    out.tracks.push_back(drive(track, lanes[k], graph, params, seed, corners, counts));
  }
  if (report) *report = counts;
  return out;
}

std::vector<TrackLanes> truth_lanes(const GroundTruth& truth, const map::LaneGraph& graph) {
  // truth.lane_ids is small (lanes in use): resolve each once.
  std::vector<std::optional<map::LaneIndex>> by_truth_index;
  by_truth_index.reserve(truth.lane_ids.size());
  for (const std::string& id : truth.lane_ids) by_truth_index.push_back(graph.find(id));
  std::vector<TrackLanes> out;
  out.reserve(truth.vehicles.size());
  for (const VehicleTruth& v : truth.vehicles) {
    TrackLanes lanes;
    lanes.reserve(v.samples.size());
    for (const TruthSample& s : v.samples) lanes.push_back(by_truth_index.at(s.lane));
    out.push_back(std::move(lanes));
  }
  return out;
}

}  // namespace actseq::sim
