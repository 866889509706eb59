// Argoverse 1 forecasting CSV reader and writer: one pass over the buffer with string_views, no streams per field.
#include "actseq/data/argoverse_csv.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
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

// Splits one line at commas into `fields` (cleared first). No quoting: Argoverse fields never contain commas.
void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  while (true) {
    const std::size_t comma = line.find(',');
    if (comma == std::string_view::npos) {
      fields.push_back(line);
      return;
    }
    fields.push_back(line.substr(0, comma));
    line.remove_prefix(comma + 1);
  }
}

// Walks the buffer line by line, tracking 1-based line numbers; strips a trailing '\r' (CRLF files).
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : rest_(text) {}

  bool next(std::string_view& line) {
    if (rest_.empty()) return false;
    const char* newline = static_cast<const char*>(std::memchr(rest_.data(), '\n', rest_.size()));
    const std::size_t length = newline ? static_cast<std::size_t>(newline - rest_.data()) : rest_.size();
    line = rest_.substr(0, length);
    rest_.remove_prefix(newline ? length + 1 : length);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_number_;
    return true;
  }
  long line_number() const { return line_number_; }
  // True if everything after the current line is blank (trailing empty lines are tolerated, inner ones are not).
  bool only_blank_left() const { return rest_.find_first_not_of("\r\n") == std::string_view::npos; }

 private:
  std::string_view rest_;
  long line_number_ = 0;
};

struct Header {
  std::array<std::size_t, column_count> position{};  // where each required column sits in a row
  std::size_t field_count = 0;
};

Header parse_header(std::string_view line, const std::string& source) {
  std::vector<std::string_view> fields;
  split_fields(line, fields);
  Header header;
  header.field_count = fields.size();
  std::array<std::optional<std::size_t>, column_count> found;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string_view name = trim(fields[i]);
    for (std::size_t c = 0; c < column_count; ++c) {
      if (name != column_names[c]) continue;
      if (found[c]) throw InputError(source, 1, fmt::format("wrong header: column {} appears twice", name));
      found[c] = i;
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

}  // namespace

Scene parse_argoverse_csv(std::string_view text, const std::string& source) {
  if (trim(text).empty()) throw InputError(source, std::nullopt, "empty file (expected an Argoverse CSV header)");
  LineCursor cursor(text);
  std::string_view line;
  cursor.next(line);
  if (line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);  // UTF-8 byte order mark from spreadsheet tools
  const Header header = parse_header(line, source);

  Scene scene;
  scene.source = source;
  // Track ids view into `text`, which outlives the parse; most rows hit the same few tracks.
  std::unordered_map<std::string_view, std::size_t> track_of_id;
  std::optional<std::string_view> city;
  long city_line = 0;
  std::vector<std::string_view> fields;
  fields.reserve(header.field_count);

  while (cursor.next(line)) {
    const long line_number = cursor.line_number();
    if (trim(line).empty()) {
      if (cursor.only_blank_left()) break;
      throw InputError(source, line_number, "empty line inside the data");
    }
    split_fields(line, fields);
    if (fields.size() != header.field_count) {
      throw InputError(
          source, line_number,
          fmt::format("wrong field count: {} fields, the header has {}", fields.size(), header.field_count));
    }
    const auto field = [&](Column c) { return trim(fields[header.position[c]]); };

    const double t_s = parse_number(field(timestamp), "TIMESTAMP", source, line_number);
    const double x_m = parse_number(field(x), "X", source, line_number);
    const double y_m = parse_number(field(y), "Y", source, line_number);
    const std::string_view type_text = field(object_type);
    const std::optional<ObjectType> type = parse_object_type(type_text);
    if (!type) {
      throw InputError(source, line_number,
                       fmt::format("unknown OBJECT_TYPE '{}' (expected AGENT, AV or OTHERS)", type_text));
    }
    const std::string_view id = field(track_id);
    if (id.empty()) throw InputError(source, line_number, "empty TRACK_ID");
    const std::string_view row_city = field(city_name);
    if (row_city.empty()) throw InputError(source, line_number, "empty CITY_NAME");
    if (!city) {
      city = row_city;
      city_line = line_number;
    } else if (row_city != *city) {
      throw InputError(source, line_number,
                       fmt::format("mixed CITY_NAME: '{}' here, '{}' on line {}", row_city, *city, city_line));
    }

    auto [it, inserted] = track_of_id.try_emplace(id, scene.tracks.size());
    if (inserted) {
      Track track;
      track.id = std::string(id);
      track.type = *type;
      scene.tracks.push_back(std::move(track));
    }
    Track& track = scene.tracks[it->second];
    if (track.type != *type) {
      throw InputError(source, line_number,
                       fmt::format("track {} changes OBJECT_TYPE from {} to {}", id, to_string(track.type), type_text));
    }
    if (!track.samples.empty() && t_s <= track.samples.back().t_s) {
      // Samples so far are strictly increasing, so a binary search tells a duplicate from an out-of-order row.
      const bool duplicate =
          std::binary_search(track.samples.begin(), track.samples.end(), TrackSample{t_s, 0, 0},
                             [](const TrackSample& a, const TrackSample& b) { return a.t_s < b.t_s; });
      if (duplicate) {
        throw InputError(source, line_number,
                         fmt::format("duplicated row for TRACK_ID {} at TIMESTAMP {}", id, field(timestamp)));
      }
      throw InputError(source, line_number,
                       fmt::format("non-increasing TIMESTAMP {} for TRACK_ID {} (previous row of this track: {})",
                                   field(timestamp), id, track.samples.back().t_s));
    }
    track.samples.push_back({t_s, x_m, y_m});
  }
  if (scene.tracks.empty()) throw InputError(source, cursor.line_number(), "no data rows after the header");
  scene.city = std::string(*city);
  return scene;
}

Scene read_argoverse_csv(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  return parse_argoverse_csv(text, path.string());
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
