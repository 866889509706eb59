#include "actseq/sim/online_recording.hpp"

#include <fmt/format.h>

#include <cmath>
#include <deque>
#include <utility>

#include "actseq/core/error.hpp"
#include "driver_behaviour_model.hpp"
#include "track_noise.hpp"

namespace actseq::sim {

struct OnlineRecorder::Corners {
  explicit Corners(const map::LaneGraph& graph) : cuts(graph) {}
  detail::CornerCuts cuts;
};

struct OnlineRecorder::Track {
  Track(const NoiseParams& params, std::uint64_t seed, const std::string& id)
      : noise(params, seed, id),
        wander(detail::draw_wander(params.driver, seed, id)),
        corner_fraction(detail::draw_corner_cut_fraction(params.driver, seed, id)) {}

  struct TimedOffset {
    double t_s = 0;
    geometry::Point offset = geometry::Point::Zero();
  };

  detail::TrackNoise noise;
  detail::Wander wander;
  double corner_fraction = 0;
  double odometer_m = 0;
  std::optional<data::TrackSample> last_clean;
  std::deque<TimedOffset> recent;  // offsets of the last smoothing_s, oldest first
  geometry::Point recent_sum = geometry::Point::Zero();
};

OnlineRecorder::OnlineRecorder(const map::LaneGraph& graph, const NoiseParams& params, std::uint64_t seed)
    : graph_(&graph), params_(params), seed_(seed), corners_(std::make_unique<Corners>(graph)) {
  params_.validate();
}

OnlineRecorder::OnlineRecorder(OnlineRecorder&&) noexcept = default;
OnlineRecorder& OnlineRecorder::operator=(OnlineRecorder&&) noexcept = default;
OnlineRecorder::~OnlineRecorder() = default;

std::optional<data::TrackSample> OnlineRecorder::record(const std::string& id, const data::TrackSample& clean,
                                                        std::optional<map::LaneIndex> lane) {
  auto found = tracks_.find(id);
  if (found == tracks_.end()) found = tracks_.emplace(id, std::make_unique<Track>(params_, seed_, id)).first;
  Track& track = *found->second;
  if (track.last_clean && !(clean.t_s > track.last_clean->t_s))
    throw InternalError(fmt::format("online recording of {}: sample at {} s does not follow {} s", id, clean.t_s,
                                    track.last_clean->t_s));
  if (lane && lane->value() >= graph_->size())
    throw InternalError(
        fmt::format("online recording of {}: lane index {} of a {}-lane graph", id, lane->value(), graph_->size()));

  data::TrackSample driven = clean;
  const DriverBehaviourParams& driver = params_.driver;
  if (driver.enabled) {
    if (track.last_clean)
      track.odometer_m += std::hypot(clean.x_m - track.last_clean->x_m, clean.y_m - track.last_clean->y_m);
    // The offset along the truth lane's normal (left of travel), as make_recording computes it.
    geometry::Point offset = geometry::Point::Zero();
    if (lane) {
      const geometry::Projection on_lane = graph_->project(*lane, {clean.x_m, clean.y_m});
      const geometry::Point normal(-std::sin(on_lane.heading_rad), std::cos(on_lane.heading_rad));
      offset = (track.wander.at(track.odometer_m) +
                corners_->cuts.pull_m(*lane, on_lane.s_m, track.corner_fraction, driver.corner_cut_max_m)) *
               normal;
    }
    // Trailing moving average (the recording's is centred: it would need the next half second).
    track.recent.push_back({clean.t_s, offset});
    track.recent_sum += offset;
    while (track.recent.front().t_s < clean.t_s - driver.smoothing_s - detail::time_tolerance_s) {
      track.recent_sum -= track.recent.front().offset;
      track.recent.pop_front();
    }
    const geometry::Point mean = track.recent_sum / static_cast<double>(track.recent.size());
    driven.x_m += mean.x();
    driven.y_m += mean.y();
  }
  track.last_clean = clean;

  ++samples_in_;
  std::optional<data::TrackSample> recorded = track.noise.next(driven);
  if (!recorded) ++samples_dropped_;
  return recorded;
}

}  // namespace actseq::sim
