#include "actseq/data/track.hpp"

namespace actseq::data {

std::string_view to_string(ObjectType type) {
  switch (type) {
    case ObjectType::agent:
      return "AGENT";
    case ObjectType::av:
      return "AV";
    case ObjectType::others:
      return "OTHERS";
  }
  return "OTHERS";
}

std::optional<ObjectType> parse_object_type(std::string_view text) {
  if (text == "AGENT") return ObjectType::agent;
  if (text == "AV") return ObjectType::av;
  if (text == "OTHERS") return ObjectType::others;
  return std::nullopt;
}

std::optional<TrackIndex> Scene::find(std::string_view track_id) const {
  for (std::size_t i = 0; i < tracks.size(); ++i)
    if (tracks[i].id == track_id) return TrackIndex(static_cast<std::uint32_t>(i));
  return std::nullopt;
}

std::optional<TrackIndex> Scene::focal() const {
  for (std::size_t i = 0; i < tracks.size(); ++i)
    if (tracks[i].type == ObjectType::agent) return TrackIndex(static_cast<std::uint32_t>(i));
  return std::nullopt;
}

}  // namespace actseq::data
