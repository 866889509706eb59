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
  if (degradation.delay_s == 0 && degradation.miss_share == 0) return truth;
  SplitMix draw(degradation.seed);
  std::vector<LaneChangeEvent> events;
  for (const LaneChangeEvent& e : truth.events()) {
    const bool missed = draw.uniform() < degradation.miss_share;  // drawn for every change: misses do not shift
    if (missed) continue;
    events.push_back({e.vehicle_id, e.start_s + degradation.delay_s, e.end_s + degradation.delay_s, e.direction});
  }
  return LaneChangeTimeline(std::move(events));
}

FalseAlarms::FalseAlarms(const LaneChangeTimeline& truth, const OracleDegradation& degradation)
    : seed_(degradation.seed) {
  degradation.validate();
  if (degradation.false_alarms_per_change == 0 || truth.events().empty()) return;
  std::size_t changers = 0;  // the events are sorted by vehicle
  double first_s = truth.events().front().start_s;
  double last_s = first_s;
  for (std::size_t k = 0; k < truth.events().size(); ++k) {
    const LaneChangeEvent& e = truth.events()[k];
    if (k == 0 || truth.events()[k - 1].vehicle_id != e.vehicle_id) ++changers;
    first_s = std::min(first_s, e.start_s);
    last_s = std::max(last_s, e.end_s);
  }
  const double slots = std::max(1.0, (last_s - first_s) / slot_s);
  const double changes_per_slot = static_cast<double>(truth.events().size()) / (static_cast<double>(changers) * slots);
  slot_probability_ = std::min(1.0, degradation.false_alarms_per_change * changes_per_slot);
}

LaneChangeOutlook FalseAlarms::outlook(const std::string& vehicle_id, double now_s, double horizon_s) const {
  LaneChangeOutlook outlook;
  if (slot_probability_ == 0) return outlook;
  // FNV-1a of the id: the vehicle's part of the draw.
  std::uint64_t id_hash = 0xCBF29CE484222325ULL;
  for (const char c : vehicle_id) id_hash = (id_hash ^ static_cast<unsigned char>(c)) * 0x100000001B3ULL;
  const auto first = static_cast<std::int64_t>(std::floor(now_s / slot_s));
  const auto last = static_cast<std::int64_t>(std::floor((now_s + horizon_s) / slot_s));
  for (std::int64_t slot = first; slot <= last; ++slot) {
    SplitMix draw(seed_ ^ id_hash ^ (static_cast<std::uint64_t>(slot) * 0xD1B54A32D192ED03ULL));
    if (draw.uniform() >= slot_probability_) continue;
    (draw.uniform() < 0.5 ? outlook.change_left : outlook.change_right) = 1.0;
  }
  return outlook;
}

}  // namespace actseq::replay
