// Traffic-light states of one recording (a SUMO run): the record a run folder and a dataset store beside the map,
// its text format, and the lookup of a lane's state at a time.
//
// Which lane carries a signal: the junction (internal) lane of each signalled link, i.e. the lane a vehicle drives
// through the junction on when it takes that link. An approach lane is not used: one approach lane feeds several
// links that can show different states at once (a shared left/straight lane with a protected straight phase, or
// SUMO's minor-green left beside a priority-green straight), while a junction lane belongs to exactly one link, so
// its state is never ambiguous. A vehicle waiting at a red light stands on the approach lane just before the
// junction lanes that read "stop". Links without a junction lane (a network built without internal links) carry no
// state and are not recorded.
//
// File format (UTF-8 text, "\n" line ends; signals.csv in a run folder, signals/<map key>.csv in a dataset):
//
//   # actseq-signals 1 step_length_s=0.1
//   STEP,LANE_ID,STATE
//   1,:C_0_0,G
//   1,:C_1_0,r
//   301,:C_0_0,y
//
// Only changes are stored: a row says that from simulation step STEP (time STEP * step_length_s) on, the link
// through lane LANE_ID shows STATE, SUMO's signal letter (getRedYellowGreenState): r red, y amber, u red-amber,
// s stop-then-go (right turn on red) read "stop"; g (minor green, yield) and G (priority green) read "go"; o and O
// (signal off) read "unknown". Rows are sorted by step, then lane id; a lane appears at most once per step and
// only when its letter differs from its previous row. Before a lane's first row its state is unknown. A record with
// the header alone is a recording whose network has no traffic lights (known: none), which differs from a dataset
// without signal records (unknown).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace actseq::data {

inline constexpr std::uint32_t kSignalFormatVersion = 1;

// What a signal letter tells a driver: stop (red, amber, red-amber, stop-then-go) or go (green).
enum class SignalState : std::uint8_t { stop, go };
// SUMO's letter as a state; nullopt for a signal that is off (o, O). InputError-free: unknown letters are nullopt.
std::optional<SignalState> signal_state_of(char sumo_letter);
// True for the letters SUMO uses: r y u s g G o O.
bool valid_signal_letter(char letter);

// One change of a lane's letter.
struct SignalChange {
  std::uint64_t step = 0;  // simulation step (time = step * step_length_s)
  std::string lane_id;     // the junction lane of the link (SUMO lane id)
  char letter = 'r';       // SUMO's signal letter
  bool operator==(const SignalChange&) const = default;
};

struct SignalRecord {
  double step_length_s = 0.1;
  std::vector<SignalChange> changes;  // sorted by (step, lane id), state changes only
  bool operator==(const SignalRecord&) const = default;
};

// The text above. Throws InternalError for a record that breaks the ordering rules.
std::string format_signal_record(const SignalRecord& record);
// Parses and checks the text (header, columns, order, letters, no repeated letter); InputError naming `source` and
// the line.
SignalRecord parse_signal_record(std::string_view text, const std::string& source);

// A record indexed by lane for lookups: the letter of each lane at a simulation time.
class SignalTimeline {
 public:
  explicit SignalTimeline(const SignalRecord& record);

  double step_length_s() const { return step_length_s_; }
  // The lanes with at least one row, sorted by id; positions in this list are the `lane` of state_at.
  const std::vector<std::string>& lane_ids() const { return lane_ids_; }
  // The simulation step of time t_s (rounded to the nearest step).
  std::uint64_t step_at(double t_s) const;
  // The letter lane_ids()[lane] shows at `step`; nullopt before its first row.
  std::optional<char> letter_at(std::size_t lane, std::uint64_t step) const;

 private:
  struct Row {
    std::uint64_t step = 0;
    char letter = 'r';
  };
  double step_length_s_ = 0.1;
  std::vector<std::string> lane_ids_;
  std::vector<std::vector<Row>> rows_;  // per lane, ascending step
};

}  // namespace actseq::data
