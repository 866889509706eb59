// Traffic-light state records: text format, parsing with line numbers, and the per-lane lookup.
#include "actseq/data/signals.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"

namespace actseq::data {

namespace {

constexpr std::string_view kHeaderStart = "# actseq-signals ";
constexpr std::string_view kStepLengthKey = "step_length_s=";
constexpr std::string_view kColumns = "STEP,LANE_ID,STATE";

[[noreturn]] void fail_at(const std::string& source, std::size_t line, const std::string& what) {
  throw InputError(source, static_cast<long>(line), what);
}

bool in_order(const SignalChange& a, const SignalChange& b) {
  return a.step < b.step || (a.step == b.step && a.lane_id < b.lane_id);
}

}  // namespace

std::optional<SignalState> signal_state_of(char sumo_letter) {
  switch (sumo_letter) {
    case 'r':
    case 'y':
    case 'u':
    case 's':
      return SignalState::stop;
    case 'g':
    case 'G':
      return SignalState::go;
    default:
      return std::nullopt;
  }
}

bool valid_signal_letter(char letter) { return std::string_view("ryusgGoO").find(letter) != std::string_view::npos; }

std::string format_signal_record(const SignalRecord& record) {
  std::string out = fmt::format("{}{} {}{}\n{}\n", kHeaderStart, kSignalFormatVersion, kStepLengthKey,
                                record.step_length_s, kColumns);
  for (std::size_t i = 0; i < record.changes.size(); ++i) {
    const SignalChange& c = record.changes[i];
    if (i > 0 && !in_order(record.changes[i - 1], c))
      throw InternalError(
          fmt::format("signal record: change {} ({} at step {}) is out of order", i, c.lane_id, c.step));
    fmt::format_to(std::back_inserter(out), "{},{},{}\n", c.step, c.lane_id, c.letter);
  }
  return out;
}

SignalRecord parse_signal_record(std::string_view text, const std::string& source) {
  SignalRecord record;
  std::size_t line_number = 0;
  std::size_t pos = 0;
  std::map<std::string, char, std::less<>> last_letter;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    const auto fail = [&](const std::string& what) { fail_at(source, line_number, what); };
    if (line_number == 1) {
      if (!line.starts_with(kHeaderStart)) fail("not an actseq signal record (no '# actseq-signals' header)");
      const std::string_view rest = line.substr(kHeaderStart.size());
      const std::size_t space = rest.find(' ');
      const std::optional<std::int64_t> version = parse_int(rest.substr(0, space));
      if (version.value_or(-1) != kSignalFormatVersion)
        fail(fmt::format("signal record format '{}', expected {}", rest.substr(0, space), kSignalFormatVersion));
      const std::string_view step = space == std::string_view::npos ? "" : rest.substr(space + 1);
      const std::optional<double> length =
          step.starts_with(kStepLengthKey) ? parse_finite_double(step.substr(kStepLengthKey.size())) : std::nullopt;
      const double step_length_s = length.value_or(0.0);
      if (!(step_length_s > 0)) fail("the header needs step_length_s=<seconds> > 0");
      record.step_length_s = step_length_s;
      continue;
    }
    if (line_number == 2) {
      if (line != kColumns) fail(fmt::format("expected the columns '{}'", kColumns));
      continue;
    }
    const std::size_t comma1 = line.find(',');
    const std::size_t comma2 = comma1 == std::string_view::npos ? comma1 : line.find(',', comma1 + 1);
    if (comma2 == std::string_view::npos || line.find(',', comma2 + 1) != std::string_view::npos)
      fail("expected 3 fields: STEP,LANE_ID,STATE");
    const std::optional<std::int64_t> step = parse_int(line.substr(0, comma1));
    const std::string_view lane = line.substr(comma1 + 1, comma2 - comma1 - 1);
    const std::string_view letter = line.substr(comma2 + 1);
    const std::int64_t step_number = step.value_or(-1);
    if (step_number < 0) fail(fmt::format("bad step '{}'", line.substr(0, comma1)));
    if (lane.empty()) fail("empty lane id");
    if (letter.size() != 1 || !valid_signal_letter(letter.front()))
      fail(fmt::format("bad signal state '{}' (one of r y u s g G o O)", letter));
    SignalChange change{static_cast<std::uint64_t>(step_number), std::string(lane), letter.front()};
    if (!record.changes.empty() && !in_order(record.changes.back(), change))
      fail(fmt::format("row out of order (step {}, lane {}): rows go by step, then lane id", change.step, lane));
    const auto [it, first] = last_letter.try_emplace(change.lane_id, change.letter);
    if (!first) {
      if (it->second == change.letter)
        fail(fmt::format("lane {} repeats state '{}': only changes are stored", lane, change.letter));
      it->second = change.letter;
    }
    record.changes.push_back(std::move(change));
  }
  if (line_number < 2) fail_at(source, line_number + 1, "truncated signal record (no column line)");
  return record;
}

SignalTimeline::SignalTimeline(const SignalRecord& record) : step_length_s_(record.step_length_s) {
  for (const SignalChange& c : record.changes) lane_ids_.push_back(c.lane_id);
  std::sort(lane_ids_.begin(), lane_ids_.end());
  lane_ids_.erase(std::unique(lane_ids_.begin(), lane_ids_.end()), lane_ids_.end());
  rows_.resize(lane_ids_.size());
  for (const SignalChange& c : record.changes) {  // in step order: each lane's rows come out ascending
    const auto lane =
        static_cast<std::size_t>(std::lower_bound(lane_ids_.begin(), lane_ids_.end(), c.lane_id) - lane_ids_.begin());
    rows_[lane].push_back({c.step, c.letter});
  }
}

std::uint64_t SignalTimeline::step_at(double t_s) const {
  const double step = std::round(t_s / step_length_s_);
  return step <= 0 ? 0 : static_cast<std::uint64_t>(step);
}

std::optional<char> SignalTimeline::letter_at(std::size_t lane, std::uint64_t step) const {
  const std::vector<Row>& rows = rows_.at(lane);
  const auto after =
      std::upper_bound(rows.begin(), rows.end(), step, [](std::uint64_t s, const Row& row) { return s < row.step; });
  if (after == rows.begin()) return std::nullopt;
  return std::prev(after)->letter;
}

}  // namespace actseq::data
