// Per-track random streams of the recording model: one seed per (run seed, track id, purpose), so a track's draws
// depend neither on the other tracks nor on the other parts of the model.
#pragma once

#include <cstdint>
#include <string_view>

namespace actseq::sim::detail {

// splitmix64 (Steele, Lea, Flood 2014): mixes seed and id hash into an independent stream seed.
inline std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return h;
}

// The detector noise stream of a track (the formula recordings have always used: keep it, or every noisy
// recording changes).
inline std::uint64_t noise_stream_seed(std::uint64_t seed, std::string_view track_id) {
  return mix(seed ^ mix(fnv1a(track_id)));
}

// A driver-behaviour stream of a track; `purpose` keeps wander, corner cutting and cuts apart.
inline std::uint64_t driver_stream_seed(std::uint64_t seed, std::string_view track_id, std::uint64_t purpose) {
  return mix(mix(seed ^ 0xd1b54a32d192ed03ULL) ^ mix(fnv1a(track_id) + purpose));
}

}  // namespace actseq::sim::detail
