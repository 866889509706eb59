// SignalRecorder: one row per lane whose letter changed, in (step, lane id) order.
#include "actseq/sim/signal_recorder.hpp"

#include <algorithm>
#include <vector>

namespace actseq::sim {

SignalRecorder::SignalRecorder(double step_length_s) { record_.step_length_s = step_length_s; }

void SignalRecorder::observe(const Simulator& simulator, std::uint64_t step) {
  std::vector<LaneSignalLetter> letters = simulator.signal_letters();
  // Stable: a lane listed twice (two links through one junction lane) keeps the simulator's first entry.
  std::stable_sort(letters.begin(), letters.end(),
                   [](const LaneSignalLetter& a, const LaneSignalLetter& b) { return a.lane_id < b.lane_id; });
  for (std::size_t i = 0; i < letters.size(); ++i) {
    const LaneSignalLetter& s = letters[i];
    if (i > 0 && letters[i - 1].lane_id == s.lane_id) continue;
    const auto [it, first] = last_letter_.try_emplace(s.lane_id, s.letter);
    if (!first) {
      if (it->second == s.letter) continue;
      it->second = s.letter;
    }
    record_.changes.push_back({step, s.lane_id, s.letter});
  }
}

data::SignalRecord SignalRecorder::finish() && { return std::move(record_); }

}  // namespace actseq::sim
