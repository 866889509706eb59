// What an Argoverse forecasting recording holds (`actseq tracks info`): tracks per object type, durations, the
// scene's span, the sampling step and the gaps in it, the focal track.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include "actseq/data/track.hpp"

namespace actseq::data {

// A step longer than this many median steps counts as a gap (a dropped sample at 10 Hz gives 2x).
inline constexpr double kGapFactor = 1.5;

struct TrackGap {
  double dt_s = 0;
  std::string track_id;
  double after_t_s = 0;  // timestamp of the sample before the gap
};

struct TracksSummary {
  std::string city;
  std::size_t tracks = 0;
  std::size_t samples = 0;
  std::array<std::size_t, 3> per_type{};  // indexed by ObjectType
  double duration_min_s = 0;
  double duration_mean_s = 0;
  double duration_max_s = 0;
  double first_t_s = 0;
  double last_t_s = 0;
  std::optional<double> median_dt_s;  // none when no track has two samples
  std::size_t gap_count = 0;
  std::optional<TrackGap> largest_gap;
  std::optional<std::string> focal_id;
  double focal_duration_s = 0;
  std::size_t focal_samples = 0;
};

TracksSummary summarize_tracks(const Scene& scene);

}  // namespace actseq::data
