// Late, incomplete and noisy versions of the oracle's lane-change timeline.
#include "actseq/replay/oracle_degradation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "actseq/core/error.hpp"

namespace actseq::replay {
namespace {

// splitmix64: a small, well-mixed generator whose draws do not depend on the standard library.
class SplitMix {
 public:
  explicit SplitMix(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }
  double uniform() { return static_cast<double>(next() >> 11U) * 0x1.0p-53; }  // [0, 1)

 private:
  std::uint64_t state_;
};

void check_range(const char* name, double value, double min, double max) {
  if (!std::isfinite(value) || value < min || value > max)
    throw ConfigError(fmt::format("oracle degradation: {} = {} is out of range [{}, {}]", name, value, min, max));
}

}  // namespace

void OracleDegradation::validate() const {
  check_range("delay_s", delay_s, 0.0, 3.0);
  check_range("miss_share", miss_share, 0.0, 1.0);
  check_range("false_alarms_per_change", false_alarms_per_change, 0.0, 5.0);
}

LaneChangeTimeline degrade_timeline(const LaneChangeTimeline& truth, const OracleDegradation& degradation) {
  degradation.validate();
  if (!degradation.degrades()) return truth;
  SplitMix draw(degradation.seed);
  std::vector<LaneChangeEvent> events;
  std::vector<std::string> vehicles;  // of the timeline, sorted (the events are sorted by vehicle)
  double first_s = truth.events().empty() ? 0.0 : truth.events().front().start_s;
  double last_s = first_s;
  for (const LaneChangeEvent& e : truth.events()) {
    if (vehicles.empty() || vehicles.back() != e.vehicle_id) vehicles.push_back(e.vehicle_id);
    first_s = std::min(first_s, e.start_s);
    last_s = std::max(last_s, e.end_s);
    const bool missed = draw.uniform() < degradation.miss_share;  // drawn for every change: misses do not shift
    if (missed) continue;
    events.push_back({e.vehicle_id, e.start_s + degradation.delay_s, e.end_s + degradation.delay_s, e.direction});
  }
  const auto false_alarms = static_cast<std::size_t>(
      std::lround(degradation.false_alarms_per_change * static_cast<double>(truth.events().size())));
  constexpr double false_alarm_s = 3.0;
  for (std::size_t k = 0; k < false_alarms && !vehicles.empty(); ++k) {
    const std::string& vehicle = vehicles[static_cast<std::size_t>(draw.next() % vehicles.size())];
    const double start_s = first_s + draw.uniform() * std::max(0.0, last_s - first_s);
    const Side side = draw.uniform() < 0.5 ? Side::left : Side::right;
    events.push_back({vehicle, start_s, start_s + false_alarm_s, side});
  }
  return LaneChangeTimeline(std::move(events));
}

}  // namespace actseq::replay
