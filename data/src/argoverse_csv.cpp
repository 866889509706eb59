// Argoverse 1 forecasting CSV reader and writer: one pass over the buffer with string_views, no streams per field.
#include "actseq/data/argoverse_csv.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"

namespace actseq::data {

namespace {

enum Column : std::size_t { timestamp, track_id, object_type, x, y, city_name, column_count };
constexpr std::array<std::string_view, column_count> column_names{"TIMESTAMP", "TRACK_ID", "OBJECT_TYPE",
                                                                  "X",         "Y",        "CITY_NAME"};

// Header TIMESTAMP,...: where each required column sits in a row.
struct Header {
  std::array<std::size_t, column_count> position{};
  std::size_t field_count = 0;
  std::vector<std::optional<Column>> column_at;  // per field of a row: the required column it holds, if any
};

// Splits one line at commas. No quoting: Argoverse fields never contain commas.
std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  while (true) {
    const std::size_t comma = line.find(',');
    if (comma == std::string_view::npos) {
      fields.push_back(line);
      return fields;
    }
    fields.push_back(line.substr(0, comma));
    line.remove_prefix(comma + 1);
  }
}

Header parse_header(std::string_view line, const std::string& source) {
  const std::vector<std::string_view> fields = split_fields(line);
  Header header;
  header.field_count = fields.size();
  header.column_at.resize(fields.size());
  std::array<std::optional<std::size_t>, column_count> found;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string_view name = trim(fields[i]);
    for (std::size_t c = 0; c < column_count; ++c) {
      if (name != column_names[c]) continue;
      if (found[c]) throw InputError(source, 1, fmt::format("wrong header: column {} appears twice", name));
      found[c] = i;
      header.column_at[i] = static_cast<Column>(c);
    }
  }
  std::vector<std::string> missing;
  for (std::size_t c = 0; c < column_count; ++c) {
    if (found[c])
      header.position[c] = *found[c];
    else
      missing.emplace_back(column_names[c]);
  }
  if (!missing.empty()) {
    throw InputError(source, 1,
                     fmt::format("wrong header: missing column{} {} (expected TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,"
                                 "CITY_NAME in any order, got '{}')",
                                 missing.size() == 1 ? "" : "s", fmt::join(missing, ", "), line));
  }
  return header;
}

double parse_number(std::string_view field, std::string_view column, const std::string& source, long line) {
  const std::optional<double> value = parse_finite_double(field);
  if (!value) throw InputError(source, line, fmt::format("bad {} value '{}' (need a finite number)", column, field));
  return *value;
}

// A coordinate beyond this is a unit or parsing mistake, not a place (the lane graph draws the same line), and
// squared in the smoother it would overflow to inf/NaN.
double parse_coordinate(std::string_view field, std::string_view column, const std::string& source, long line) {
  const double value = parse_number(field, column, source, line);
  if (std::abs(value) > max_abs_coordinate_m)
    throw InputError(
        source, line,
        fmt::format("{} value '{}' is out of range (|{}| <= {:g} m)", column, field, column, max_abs_coordinate_m));
  return value;
}

// Seconds; nanosecond timestamps (1.6e18) and the like would make every step's time step meaningless.
double parse_timestamp(std::string_view field, const std::string& source, long line) {
  const double value = parse_number(field, "TIMESTAMP", source, line);
  if (std::abs(value) > max_abs_timestamp_s)
    throw InputError(
        source, line,
        fmt::format("TIMESTAMP value '{}' is out of range (seconds, |TIMESTAMP| <= {:g})", field, max_abs_timestamp_s));
  return value;
}

// One data row, checked on its own (the checks across rows are the reader's); views point into the line.
struct ParsedRow {
  TrackSample sample;
  ObjectType type = ObjectType::others;
  std::string_view track_id, city, timestamp_text, type_text;
};

ParsedRow parse_row(std::string_view line, const Header& header, const std::string& source, long line_number) {
  std::array<std::string_view, column_count> fields;
  std::size_t field_count = 0;
  for (std::size_t at = 0;; ++field_count) {
    const std::size_t comma = std::min(line.find(',', at), line.size());
    if (field_count < header.column_at.size())
      if (const std::optional<Column> column = header.column_at[field_count])
        fields[*column] = trim(line.substr(at, comma - at));
    if (comma == line.size()) break;
    at = comma + 1;
  }
  ++field_count;
  if (field_count != header.field_count) {
    throw InputError(source, line_number,
                     fmt::format("wrong field count: {} fields, the header has {}", field_count, header.field_count));
  }
  ParsedRow row;
  row.sample.t_s = parse_timestamp(fields[timestamp], source, line_number);
  row.sample.x_m = parse_coordinate(fields[x], "X", source, line_number);
  row.sample.y_m = parse_coordinate(fields[y], "Y", source, line_number);
  row.type_text = fields[object_type];
  const std::optional<ObjectType> type = parse_object_type(row.type_text);
  if (!type) {
    throw InputError(source, line_number,
                     fmt::format("unknown OBJECT_TYPE '{}' (expected AGENT, AV or OTHERS)", row.type_text));
  }
  row.type = *type;
  row.track_id = fields[track_id];
  if (row.track_id.empty()) throw InputError(source, line_number, "empty TRACK_ID");
  row.city = fields[city_name];
  if (row.city.empty()) throw InputError(source, line_number, "empty CITY_NAME");
  row.timestamp_text = fields[timestamp];
  return row;
}

// A line without its Windows line end ('\r' before the '\n' already cut off).
std::string_view without_carriage_return(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

// The header line without a UTF-8 byte order mark, which spreadsheet tools write.
std::string_view without_byte_order_mark(std::string_view line) {
  if (line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);
  return line;
}

struct StringHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view text) const { return std::hash<std::string_view>{}(text); }
};

// Turns the lines of a file, fed one by one, into a Scene with every check of the format; the text of a line is
// not kept, so a file can be read in pieces.
class SceneBuilder {
 public:
  explicit SceneBuilder(std::string source) : source_(std::move(source)) { scene_.source = source_; }

  // `raw` is one line without its '\n' (a trailing '\r' is stripped here).
  void add_line(std::string_view raw) {
    ++line_number_;
    if (raw.find('\0') != std::string_view::npos)
      throw InputError(source_, line_number_, "a NUL byte: this is not a text CSV file");
    if (blank_line_) {  // blank lines may only trail the data
      if (raw.find_first_not_of('\r') != std::string_view::npos)
        throw InputError(source_, *blank_line_, "empty line inside the data");
      return;
    }
    const std::string_view line = without_carriage_return(raw);
    if (!header_line_) {
      header_line_ = std::string(line);
      if (!trim(line).empty()) start_data();
      return;
    }
    if (!header_) {  // the first line was blank: text after it makes it a wrong header, else the file is empty
      if (trim(line).empty()) return;
      start_data();
    }
    if (trim(line).empty()) {
      blank_line_ = line_number_;
      return;
    }
    add_row(line);
  }

  Scene finish() {
    if (!header_) throw InputError(source_, std::nullopt, "empty file (expected an Argoverse CSV header)");
    if (scene_.tracks.empty())
      throw InputError(source_, blank_line_.value_or(line_number_), "no data rows after the header");
    scene_.city = std::move(city_);
    for (Track& track : scene_.tracks) track.samples.shrink_to_fit();  // growth slack is up to half the memory
    return std::move(scene_);
  }

 private:
  void start_data() {
    header_ = parse_header(without_byte_order_mark(*header_line_), source_);
    header_line_->clear();
    header_line_->shrink_to_fit();
  }

  void add_row(std::string_view line) {
    const long line_number = line_number_;
    const ParsedRow row = parse_row(line, *header_, source_, line_number);
    const std::string_view id = row.track_id;
    if (city_line_ == 0) {
      city_ = std::string(row.city);
      city_line_ = line_number;
    } else if (row.city != city_) {
      throw InputError(source_, line_number,
                       fmt::format("mixed CITY_NAME: '{}' here, '{}' on line {}", row.city, city_, city_line_));
    }
    const double t_s = row.sample.t_s;

    auto found = track_of_id_.find(id);
    if (found == track_of_id_.end()) {
      if (row.type == ObjectType::agent) {
        if (agent_line_ != 0) {
          throw InputError(source_, line_number,
                           fmt::format("a second AGENT track, {} (track {} is the AGENT since line {}): an Argoverse "
                                       "file has one focal track",
                                       id, scene_.tracks[agent_track_].id, agent_line_));
        }
        agent_line_ = line_number;
        agent_track_ = scene_.tracks.size();
      }
      found = track_of_id_.emplace(std::string(id), scene_.tracks.size()).first;
      Track track;
      track.id = std::string(id);
      track.type = row.type;
      scene_.tracks.push_back(std::move(track));
    }
    Track& track = scene_.tracks[found->second];
    if (track.type != row.type) {
      throw InputError(
          source_, line_number,
          fmt::format("track {} changes OBJECT_TYPE from {} to {}", id, to_string(track.type), row.type_text));
    }
    if (!track.samples.empty() && t_s <= track.samples.back().t_s) {
      // Samples so far are strictly increasing, so a binary search tells a duplicate from an out-of-order row.
      const bool duplicate =
          std::binary_search(track.samples.begin(), track.samples.end(), TrackSample{t_s, 0, 0},
                             [](const TrackSample& a, const TrackSample& b) { return a.t_s < b.t_s; });
      if (duplicate) {
        throw InputError(source_, line_number,
                         fmt::format("duplicated row for TRACK_ID {} at TIMESTAMP {}", id, row.timestamp_text));
      }
      throw InputError(source_, line_number,
                       fmt::format("non-increasing TIMESTAMP {} for TRACK_ID {} (previous row of this track: {})",
                                   row.timestamp_text, id, track.samples.back().t_s));
    }
    track.samples.push_back(row.sample);
  }

  std::string source_;
  Scene scene_;
  long line_number_ = 0;
  std::optional<std::string> header_line_;  // the first line, until it has been parsed
  std::optional<Header> header_;
  std::optional<long> blank_line_;  // the first blank line after the header: only blank lines may follow
  std::string city_;
  long city_line_ = 0;
  long agent_line_ = 0;  // where the AGENT track starts (0: none yet)
  std::size_t agent_track_ = 0;
  std::unordered_map<std::string, std::size_t, StringHash, std::equal_to<>> track_of_id_;
};

// A piece of the file, whole lines only, and what the parallel stage made of it: its rows grouped by track in
// first-appearance order. The views point into `buffer`, which the piece holds until it is merged.
struct CsvPiece {
  struct TrackRun {
    std::string_view id;
    ObjectType type = ObjectType::others;
    std::vector<TrackSample> samples;
  };
  std::string buffer;     // reused from piece to piece: growing it anew would fault in fresh pages every time
  std::string_view text;  // the piece's data lines (after the header in the first piece)
  std::vector<TrackRun> runs;
  std::string_view city;
  bool plain = true;  // false: the piece holds something only the serial reader reports rightly
  // The rows in file order and the run each belongs to, reused like `buffer`: each run's samples are then
  // allocated once at their final size instead of growing row by row.
  std::vector<TrackSample> rows;
  std::vector<std::uint32_t> run_of_row;
};

// Groups a piece's rows by track with the checks that need only the piece; anything odd leaves `plain` false.
void parse_piece(CsvPiece& piece, const Header& header, const std::string& source) {
  std::unordered_map<std::string_view, std::size_t, StringHash, std::equal_to<>> run_of_id;
  std::vector<double> last_t_s;        // per run, its latest timestamp
  std::vector<std::size_t> row_count;  // per run
  piece.runs.clear();                  // a reused piece: everything but its buffer and text starts over
  piece.city = {};
  piece.plain = true;
  piece.rows.clear();
  piece.run_of_row.clear();
  std::string_view text = piece.text;
  try {
    while (!text.empty()) {
      const std::size_t newline = std::min(text.find('\n'), text.size());
      const std::string_view line = without_carriage_return(text.substr(0, newline));
      text.remove_prefix(std::min(newline + 1, text.size()));
      if (trim(line).empty()) {  // blank lines are legal only at the end, which the serial reader tells
        piece.plain = false;
        return;
      }
      const ParsedRow row = parse_row(line, header, source, 0);
      if (piece.city.empty()) piece.city = row.city;
      const auto [found, added] = run_of_id.try_emplace(row.track_id, piece.runs.size());
      if (added) {
        piece.runs.push_back({row.track_id, row.type, {}});
        last_t_s.push_back(row.sample.t_s);
        row_count.push_back(0);
      } else if (row.sample.t_s <= last_t_s[found->second]) {
        piece.plain = false;
        return;
      }
      if (row.city != piece.city || row.type != piece.runs[found->second].type) {
        piece.plain = false;
        return;
      }
      last_t_s[found->second] = row.sample.t_s;
      ++row_count[found->second];
      piece.rows.push_back(row.sample);
      piece.run_of_row.push_back(static_cast<std::uint32_t>(found->second));
    }
    for (std::size_t r = 0; r < piece.runs.size(); ++r) piece.runs[r].samples.reserve(row_count[r]);
    for (std::size_t i = 0; i < piece.rows.size(); ++i)
      piece.runs[piece.run_of_row[i]].samples.push_back(piece.rows[i]);
  } catch (...) {  // a malformed row, or out of memory: the serial reader reports either
    piece.plain = false;
  }
}

// The tracks as the pieces are merged in file order: each track's runs are kept apart and joined once at the end,
// so no track's samples are copied and re-grown piece after piece.
class PieceMerger {
 public:
  // False when the piece breaks a rule across pieces (or within itself): the fast path gives up.
  bool merge(CsvPiece& piece) {
    if (!piece.plain) return false;
    if (piece.runs.empty()) return true;
    if (!city_)
      city_ = std::string(piece.city);
    else if (piece.city != *city_)
      return false;
    for (CsvPiece::TrackRun& run : piece.runs) {
      const auto found = track_of_id_.find(run.id);
      if (found == track_of_id_.end()) {
        if (run.type == ObjectType::agent) {
          if (has_agent_) return false;
          has_agent_ = true;
        }
        track_of_id_.emplace(std::string(run.id), tracks_.size());
        tracks_.push_back({std::string(run.id), run.type, {}});
        runs_.emplace_back().push_back(std::move(run.samples));
        continue;
      }
      const Track& track = tracks_[found->second];
      std::vector<std::vector<TrackSample>>& runs = runs_[found->second];
      if (track.type != run.type || run.samples.front().t_s <= runs.back().back().t_s) return false;
      runs.push_back(std::move(run.samples));
    }
    return true;
  }

  std::optional<Scene> finish(const std::string& source) {
    if (tracks_.empty()) return std::nullopt;  // the serial reader says why
    Scene scene;
    scene.source = source;
    scene.city = std::move(*city_);
    // Joined on all threads: copying the samples and faulting in their new pages is a fifth of the read.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tracks_.size(), 8), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        std::size_t count = 0;
        for (const auto& run : runs_[i]) count += run.size();
        std::vector<TrackSample>& samples = tracks_[i].samples;
        samples.reserve(count);
        for (const auto& run : runs_[i]) samples.insert(samples.end(), run.begin(), run.end());
        runs_[i] = {};  // freed as we go: the joined tracks reuse the memory of their runs
      }
    });
    scene.tracks = std::move(tracks_);
    return scene;
  }

 private:
  std::optional<std::string> city_;
  bool has_agent_ = false;
  std::vector<Track> tracks_;                                // samples still empty: they are in runs_
  std::vector<std::vector<std::vector<TrackSample>>> runs_;  // per track, its runs in file order
  std::unordered_map<std::string, std::size_t, StringHash, std::equal_to<>> track_of_id_;
};

}  // namespace

namespace detail {

std::optional<Scene> read_argoverse_csv_in_pieces(const std::filesystem::path& path, std::size_t piece_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  const std::string source = path.string();
  std::optional<Header> header;
  std::string carry;  // the unfinished last line of the piece before
  std::uintmax_t total = 0;
  bool at_end = false;
  std::atomic<bool> gave_up = false;
  PieceMerger merger;
  std::mutex spare_mutex;
  std::vector<std::shared_ptr<CsvPiece>> spare;  // merged pieces whose buffers the reader reuses

  const auto give_up = [&](tbb::flow_control& control) {
    gave_up = true;
    control.stop();
    return nullptr;
  };
  // Reads the next piece, cut after its last newline; the first piece's first line is the header.
  const auto read_piece = [&](tbb::flow_control& control) -> std::shared_ptr<CsvPiece> {
    if (at_end || gave_up.load()) {
      control.stop();
      return nullptr;
    }
    std::shared_ptr<CsvPiece> piece;
    {
      const std::lock_guard lock(spare_mutex);
      if (!spare.empty()) {
        piece = std::move(spare.back());
        spare.pop_back();
      }
    }
    if (!piece) piece = std::make_shared<CsvPiece>();
    const std::size_t kept = carry.size();
    if (piece->buffer.size() < kept + piece_bytes) piece->buffer.resize(kept + piece_bytes);
    std::copy(carry.begin(), carry.end(), piece->buffer.begin());
    in.read(piece->buffer.data() + kept, static_cast<std::streamsize>(piece_bytes));
    const auto got = static_cast<std::size_t>(in.gcount());
    total += got;
    if (in.bad() || total > kMaxInputFileBytes) return give_up(control);
    std::string_view text(piece->buffer.data(), kept + got);
    carry.clear();
    if (got < piece_bytes) {
      at_end = true;
    } else {
      const std::size_t last_newline = text.rfind('\n');
      if (last_newline == std::string_view::npos || last_newline < kept) return give_up(control);  // a long line
      carry.assign(text.substr(last_newline + 1));
      text = text.substr(0, last_newline + 1);
    }
    if (!header) {
      const std::string_view line = text.substr(0, text.find('\n'));
      text.remove_prefix(std::min(line.size() + 1, text.size()));
      const std::string_view first = without_byte_order_mark(without_carriage_return(line));
      try {
        if (trim(first).empty()) return give_up(control);
        header = parse_header(first, source);
      } catch (const InputError&) {
        return give_up(control);
      }
    }
    piece->text = text;
    return piece;
  };
  const auto parse = [&](std::shared_ptr<CsvPiece> piece) {
    if (!gave_up.load()) parse_piece(*piece, *header, source);
    return piece;
  };
  const auto merge = [&](const std::shared_ptr<CsvPiece>& piece) {
    if (gave_up.load()) return;
    if (!merger.merge(*piece)) gave_up = true;
    const std::lock_guard lock(spare_mutex);
    spare.push_back(piece);
  };

  // Two pieces per thread in flight, so the reader never waits for a parse; at most 16, so memory stays a few MiB
  // on a big machine too (where the read, not the parse, is the limit long before).
  const auto live_pieces =
      std::min<std::size_t>(16, 2 * static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()));
  try {
    tbb::parallel_pipeline(
        live_pieces,
        tbb::make_filter<void, std::shared_ptr<CsvPiece>>(tbb::filter_mode::serial_in_order, read_piece) &
            tbb::make_filter<std::shared_ptr<CsvPiece>, std::shared_ptr<CsvPiece>>(tbb::filter_mode::parallel, parse) &
            tbb::make_filter<std::shared_ptr<CsvPiece>, void>(tbb::filter_mode::serial_in_order, merge));
  } catch (...) {  // out of memory in a read or a merge: the serial reader reports it
    return std::nullopt;
  }
  if (gave_up.load()) return std::nullopt;
  spare.clear();
  return merger.finish(source);
}

}  // namespace detail

Scene parse_argoverse_csv(std::string_view text, const std::string& source) {
  SceneBuilder builder(source);
  while (!text.empty()) {
    const std::size_t newline = std::min(text.find('\n'), text.size());
    builder.add_line(text.substr(0, newline));
    text.remove_prefix(std::min(newline + 1, text.size()));
  }
  return builder.finish();
}

Scene read_argoverse_csv(const std::filesystem::path& path) {
  // A big regular file is read in pieces on all threads (it can be read twice: the serial reader below reports
  // whatever the fast path does not take); a small file, a pipe or one thread reads serially.
  constexpr std::size_t kParallelPieceBytes = std::size_t{1} << 20;
  std::error_code size_error;
  const std::uintmax_t size =
      std::filesystem::is_regular_file(path, size_error) ? std::filesystem::file_size(path, size_error) : 0;
  if (!size_error && size > 4 * kParallelPieceBytes && tbb::this_task_arena::max_concurrency() > 1)
    if (std::optional<Scene> scene = detail::read_argoverse_csv_in_pieces(path, kParallelPieceBytes))
      return std::move(*scene);
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open " + path.string());
  SceneBuilder builder(path.string());
  // Pieces of 1 MiB: the text of a big recording is never in memory at once, only its tracks.
  constexpr std::size_t kPieceBytes = std::size_t{1} << 20;
  constexpr std::size_t kMaxLineBytes = std::size_t{4} << 20;
  std::string buffer(kPieceBytes, '\0');
  std::size_t kept = 0;  // bytes of an unfinished line at the front of `buffer`
  std::uintmax_t total = 0;
  long lines = 0;  // complete lines so far, for the message of an overlong one
  while (in) {
    if (kept == buffer.size()) {           // a line longer than the buffer
      if (buffer.size() >= kMaxLineBytes)  // no track row is that long: binary data, or not line-based text
        throw InputError(path.string(), lines + 1,
                         fmt::format("a line of over {} MiB: this is not a track CSV file", kMaxLineBytes >> 20));
      buffer.resize(2 * buffer.size());
    }
    in.read(buffer.data() + kept, static_cast<std::streamsize>(buffer.size() - kept));
    const std::size_t end = kept + static_cast<std::size_t>(in.gcount());
    total += static_cast<std::uintmax_t>(in.gcount());
    if (total > kMaxInputFileBytes)  // read_file's limit: a wrong path or an endless device, not a recording
      throw IoError(
          fmt::format("{} is over the {} GiB limit for an input file", path.string(), kMaxInputFileBytes >> 30));
    std::size_t line_start = 0;
    while (const void* newline = std::memchr(buffer.data() + line_start, '\n', end - line_start)) {
      const auto newline_at = static_cast<std::size_t>(static_cast<const char*>(newline) - buffer.data());
      builder.add_line(std::string_view(buffer.data() + line_start, newline_at - line_start));
      ++lines;
      line_start = newline_at + 1;
    }
    kept = end - line_start;
    std::memmove(buffer.data(), buffer.data() + line_start, kept);
  }
  if (in.bad()) throw IoError(fmt::format("read failed for {}: {}", path.string(), std::strerror(errno)));
  if (kept > 0) builder.add_line(std::string_view(buffer.data(), kept));
  return builder.finish();
}

std::string format_argoverse_csv(const Scene& scene) {
  const auto reject = [&](const std::string& what) {
    throw InputError(
        fmt::format("cannot write Argoverse CSV for {}: {}", scene.source.empty() ? "scene" : scene.source, what));
  };
  const auto is_plain_field = [](std::string_view text) {
    return !text.empty() && text.find_first_of(",\r\n") == std::string_view::npos && trim(text) == text;
  };
  if (!is_plain_field(scene.city)) reject(fmt::format("CITY_NAME '{}' is empty or holds a comma/newline", scene.city));

  struct Row {
    double t_s;
    std::uint32_t track;
    std::uint32_t sample;
  };
  std::vector<Row> rows;
  std::unordered_map<std::string_view, std::size_t> seen_ids;
  for (std::size_t ti = 0; ti < scene.tracks.size(); ++ti) {
    const Track& track = scene.tracks[ti];
    if (!is_plain_field(track.id)) reject(fmt::format("TRACK_ID '{}' is empty or holds a comma/newline", track.id));
    if (!seen_ids.try_emplace(track.id, ti).second) reject(fmt::format("TRACK_ID {} is used by two tracks", track.id));
    if (track.samples.empty()) reject(fmt::format("track {} has no samples (it would vanish from the file)", track.id));
    for (std::size_t si = 0; si < track.samples.size(); ++si) {
      const TrackSample& s = track.samples[si];
      if (!std::isfinite(s.t_s) || !std::isfinite(s.x_m) || !std::isfinite(s.y_m))
        reject(fmt::format("track {} sample {} is not finite", track.id, si));
      if (si > 0 && s.t_s <= track.samples[si - 1].t_s)
        reject(fmt::format("track {} has non-increasing timestamps at sample {}", track.id, si));
      rows.push_back({s.t_s, static_cast<std::uint32_t>(ti), static_cast<std::uint32_t>(si)});
    }
  }
  // Argoverse order: by timestamp, rows of one timestamp in track (first-appearance) order.
  std::sort(rows.begin(), rows.end(),
            [](const Row& a, const Row& b) { return a.t_s != b.t_s ? a.t_s < b.t_s : a.track < b.track; });

  std::string out = "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n";
  out.reserve(out.size() + rows.size() * 100);  // a typical row is ~90 characters
  std::array<char, 64> number{};
  const auto append_number = [&](double value, std::optional<int> decimals) {
    // Shortest text that reads back to the same double (microsecond timestamps survive exactly), or fixed decimals.
    const auto result = decimals ? std::to_chars(number.data(), number.data() + number.size(), value,
                                                 std::chars_format::fixed, *decimals)
                                 : std::to_chars(number.data(), number.data() + number.size(), value);
    out.append(number.data(), result.ptr);
  };
  for (const Row& row : rows) {
    const Track& track = scene.tracks[row.track];
    const TrackSample& s = track.samples[row.sample];
    append_number(s.t_s, std::nullopt);
    out += ',';
    out += track.id;
    out += ',';
    out += to_string(track.type);
    out += ',';
    append_number(s.x_m, 6);
    out += ',';
    append_number(s.y_m, 6);
    out += ',';
    out += scene.city;
    out += '\n';
  }
  return out;
}

void write_argoverse_csv(const Scene& scene, const std::filesystem::path& path) {
  write_file_atomically(path, format_argoverse_csv(scene));
}

}  // namespace actseq::data
