// Recording a run's traffic-light states: after each step, the signal letter of every signalled junction lane
// (Simulator::signal_letters), kept as changes only (data::SignalRecord, the format of data/signals.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>

#include "actseq/data/signals.hpp"
#include "actseq/sim/simulator.hpp"

namespace actseq::sim {

class SignalRecorder {
 public:
  explicit SignalRecorder(double step_length_s);

  // Call once after every Simulator::step(); `step` is the simulation step just done (time = step * step length).
  void observe(const Simulator& simulator, std::uint64_t step);
  // The rows so far (the replay reads them live, between steps).
  const data::SignalRecord& record() const { return record_; }
  data::SignalRecord finish() &&;

 private:
  data::SignalRecord record_;
  std::unordered_map<std::string, char> last_letter_;  // per junction lane, its latest row's letter
};

}  // namespace actseq::sim
