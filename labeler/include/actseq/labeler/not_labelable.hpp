// Why the labeler gives a track no labels: a typed reason that tables count, and a detail string for people.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace actseq::labeler {

enum class NotLabelableReason : unsigned char {
  too_few_samples,            // fewer than track.min_samples
  non_finite_value,           // a NaN or infinite time or coordinate
  timestamps_not_increasing,  // a sample not after the one before
  too_short,                  // shorter than track.min_duration_s
  off_map,                    // no lane within lanes.candidate_radius_m for too long (or at all)
  unconnected,                // the best lane path needs the paper's alpha: no edge in the lane graph
  uturn,                      // the lane path uses a u-turn lane
  gap_too_long,               // two samples further apart than track.max_gap_s
  wrong_way,                  // the path drives against its lanes for lanes.wrong_way_min_s
};
inline constexpr std::size_t not_labelable_reason_count = 9;

// The category a table counts, the words the detail opens with: "too few samples", "non-finite value",
// "timestamps do not increase", "too short", "off the map", "unconnected transition", "u-turn", "gap too long",
// "wrong way". (Reports and dataset statistics key their counts by these strings: changing one changes their bytes.)
std::string_view to_string(NotLabelableReason reason);

struct NotLabelable {
  NotLabelableReason reason = NotLabelableReason::unconnected;
  std::string detail;  // the category with ids, times and numbers: "u-turn: lane W>W at t=1003.40 s"
};

}  // namespace actseq::labeler
