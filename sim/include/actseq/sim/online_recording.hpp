// The recording model (noise.hpp) applied online, one step at a time, for predictions made while a simulation runs:
// a recorded sample depends only on the clean samples up to its own time.
//
// Same model as make_recording, per track and seeded the same way, with two differences a live detector forces:
// - driver behaviour: the same per-track wander and corner cutting, but the offset is averaged over the trailing
//   `smoothing_s` (the last second up to now) instead of a window centred on the sample, which needs the future;
//   no cut tracks: a vehicle is recorded from its first step (what a detector sees live starts when it appears);
// - detector noise: exactly apply_noise's (same stream per track id, same bias, noise and drops, sample by sample),
//   so with the driver behaviour disabled the online recording equals apply_noise of the clean tracks bit for bit.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "actseq/data/track.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/sim/noise.hpp"

namespace actseq::sim {

class OnlineRecorder {
 public:
  // Keeps a reference to `graph` (it must outlive the recorder). ConfigError for bad params.
  OnlineRecorder(const map::LaneGraph& graph, const NoiseParams& params, std::uint64_t seed);
  OnlineRecorder(const OnlineRecorder&) = delete;
  OnlineRecorder& operator=(const OnlineRecorder&) = delete;
  OnlineRecorder(OnlineRecorder&&) noexcept;
  OnlineRecorder& operator=(OnlineRecorder&&) noexcept;
  ~OnlineRecorder();

  // The recorded sample of vehicle `id` for its clean centre at clean.t_s (strictly increasing per vehicle; Error
  // otherwise), on `lane` (the truth lane, nullopt when the map lacks it: no lane frame, no driver offset). nullopt
  // when the detector drops the sample.
  std::optional<data::TrackSample> record(const std::string& id, const data::TrackSample& clean,
                                          std::optional<map::LaneIndex> lane);

  std::size_t samples_in() const { return samples_in_; }
  std::size_t samples_dropped() const { return samples_dropped_; }

 private:
  struct Track;
  const map::LaneGraph* graph_;
  NoiseParams params_;
  std::uint64_t seed_;
  std::map<std::string, std::unique_ptr<Track>, std::less<>> tracks_;
  struct Corners;
  std::unique_ptr<Corners> corners_;
  std::size_t samples_in_ = 0;
  std::size_t samples_dropped_ = 0;
};

}  // namespace actseq::sim
