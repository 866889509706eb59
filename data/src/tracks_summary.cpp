#include "actseq/data/tracks_summary.hpp"

#include <algorithm>
#include <limits>
#include <vector>

namespace actseq::data {

TracksSummary summarize_tracks(const Scene& scene) {
  TracksSummary s;
  s.city = scene.city;
  s.tracks = scene.tracks.size();
  s.first_t_s = std::numeric_limits<double>::infinity();
  s.last_t_s = -std::numeric_limits<double>::infinity();
  s.duration_min_s = std::numeric_limits<double>::infinity();
  std::vector<double> steps;
  for (const Track& track : scene.tracks) {
    s.samples += track.samples.size();
    ++s.per_type[static_cast<std::size_t>(track.type)];
    const double duration = track.duration_s();
    s.duration_min_s = std::min(s.duration_min_s, duration);
    s.duration_max_s = std::max(s.duration_max_s, duration);
    s.duration_mean_s += duration / static_cast<double>(scene.tracks.size());
    s.first_t_s = std::min(s.first_t_s, track.samples.front().t_s);
    s.last_t_s = std::max(s.last_t_s, track.samples.back().t_s);
    for (std::size_t i = 1; i < track.samples.size(); ++i)
      steps.push_back(track.samples[i].t_s - track.samples[i - 1].t_s);
  }
  if (const std::optional<TrackIndex> focal = scene.focal()) {
    const Track& track = scene.track(*focal);
    s.focal_id = track.id;
    s.focal_duration_s = track.duration_s();
    s.focal_samples = track.samples.size();
  }
  if (steps.empty()) return s;
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  s.median_dt_s = sorted[sorted.size() / 2];
  const double gap_threshold = kGapFactor * *s.median_dt_s;
  for (const Track& track : scene.tracks) {
    for (std::size_t i = 1; i < track.samples.size(); ++i) {
      const double dt = track.samples[i].t_s - track.samples[i - 1].t_s;
      if (dt <= gap_threshold) continue;
      ++s.gap_count;
      if (!s.largest_gap || dt > s.largest_gap->dt_s) s.largest_gap = TrackGap{dt, track.id, track.samples[i - 1].t_s};
    }
  }
  return s;
}

}  // namespace actseq::data
