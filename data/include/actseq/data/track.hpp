// Tracks and scenes: the trajectories of all agents of one recording, as read from a source.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/core/strong_type.hpp"

namespace actseq::data {

using TrackIndex = StrongIndex<struct TrackIndexTag>;

// Argoverse 1 has no object classes: AGENT is the focal vehicle, AV the recording car, OTHERS the rest.
enum class ObjectType { agent, av, others };
std::string_view to_string(ObjectType type);  // "AGENT", "AV", "OTHERS"
std::optional<ObjectType> parse_object_type(std::string_view text);

struct TrackSample {
  double t_s = 0;  // seconds (Argoverse TIMESTAMP)
  double x_m = 0;
  double y_m = 0;
};

struct Track {
  std::string id;  // source id (Argoverse TRACK_ID UUID, SUMO vehicle id)
  ObjectType type = ObjectType::others;
  std::vector<TrackSample> samples;  // strictly increasing t_s

  double duration_s() const { return samples.size() < 2 ? 0.0 : samples.back().t_s - samples.front().t_s; }
};

struct Scene {
  std::string source;  // file it came from
  std::string city;    // CITY_NAME (map reference)
  std::vector<Track> tracks;

  std::optional<TrackIndex> find(std::string_view track_id) const;
  std::optional<TrackIndex> focal() const;  // the AGENT track, if any
  const Track& track(TrackIndex i) const { return tracks.at(i.value()); }
};

}  // namespace actseq::data
