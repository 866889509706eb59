// Map format detection by content, the dispatching read_map, and the reader options' validation.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/json_sax.hpp"
#include "actseq/map/readers.hpp"
#include "reader_common.hpp"

namespace actseq::map {

std::string_view to_string(MapFormat format) {
  switch (format) {
    case MapFormat::sumo_net:
      return "sumo";
    case MapFormat::argoverse1:
      return "argoverse1";
    case MapFormat::argoverse2:
      return "argoverse2";
  }
  return "?";
}

void MapReadOptions::validate() const {
  if (!(av2_turn_threshold_deg > 0 && av2_turn_threshold_deg < av2_uturn_threshold_deg &&
        av2_uturn_threshold_deg <= 180))
    throw ConfigError(fmt::format("Argoverse 2 turn thresholds must satisfy 0 < turn ({}) < u-turn ({}) <= 180 degrees",
                                  av2_turn_threshold_deg, av2_uturn_threshold_deg));
  if (!(std::isfinite(av2_chain_max_connector_length_m) && av2_chain_max_connector_length_m >= 0))
    throw ConfigError(fmt::format("Argoverse 2 chain connector length must be a finite number of metres >= 0, not {}",
                                  av2_chain_max_connector_length_m));
  if (!(av2_chain_min_own_deg >= 0 && av2_chain_min_own_deg < av2_turn_threshold_deg))
    throw ConfigError(fmt::format("Argoverse 2 chain minimum own curve must satisfy 0 <= it ({}) < turn ({}) degrees",
                                  av2_chain_min_own_deg, av2_turn_threshold_deg));
  if (av2_centerline_points < 2)
    throw ConfigError(fmt::format("Argoverse 2 centerline points must be at least 2, not {}", av2_centerline_points));
  if (!(std::isfinite(default_width_m) && default_width_m > 0))
    throw ConfigError(fmt::format("default lane width must be a positive number of metres, not {}", default_width_m));
  if (!(build.max_lane_points >= 2 && av2_centerline_points <= build.max_lane_points))
    throw ConfigError(
        fmt::format("the most points per lane ({}) must be at least 2 and at least the Argoverse 2 centerline "
                    "points ({})",
                    build.max_lane_points, av2_centerline_points));
  if (!(build.index_cell_m > 0 && std::isfinite(build.index_cell_m)))
    throw ConfigError(fmt::format("spatial index cell size must be positive, not {}", build.index_cell_m));
}

namespace {

// Name of the first element of an XML text, skipping the declaration, comments, doctype and processing
// instructions; empty if the text does not start like XML.
std::string_view xml_root_name(std::string_view text) {
  std::size_t i = 0;
  while (true) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (i >= text.size() || text[i] != '<') return {};
    const std::string_view rest = text.substr(i);
    std::string_view terminator;
    if (rest.starts_with("<?"))
      terminator = "?>";
    else if (rest.starts_with("<!--"))
      terminator = "-->";
    else if (rest.starts_with("<!"))
      terminator = ">";
    else
      break;
    // A DOCTYPE's internal subset ("[<!ENTITY ...>]") holds '>' of its own: its end is the ']' before the '>'.
    const std::size_t subset = rest.find('[');
    const std::size_t search_from =
        terminator == ">" && subset != std::string_view::npos && subset < rest.find('>') ? rest.find(']', subset) : 0;
    if (search_from == std::string_view::npos) return {};
    const std::size_t end = rest.find(terminator, search_from);
    if (end == std::string_view::npos) return {};
    i += end + terminator.size();
  }
  const std::size_t start = i + 1;
  std::size_t stop = start;
  while (stop < text.size() && !std::isspace(static_cast<unsigned char>(text[stop])) && text[stop] != '>' &&
         text[stop] != '/')
    ++stop;
  return text.substr(start, stop - start);
}

// True if the JSON text is an object with a top-level key "lane_segments"; stops reading once it is found.
bool json_has_lane_segments(std::string_view text) {
  bool found = false;
  scan_json_keys(text, [&](const JsonKey& key) {
    if (key.depth == 1 && key.name == "lane_segments") found = true;
    return !found;  // stop early: the rest of the file is the reader's business
  });
  return found;
}

MapFormat detect_format(std::string_view text, const std::string& source) {
  std::size_t first = 0;
  if (text.starts_with("\xEF\xBB\xBF")) first = 3;  // UTF-8 byte order mark
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) ++first;
  if (first == text.size()) throw InputError(source, std::nullopt, "empty file: not a map");
  text.remove_prefix(first);
  if (text.front() == '<') {
    const std::string_view root = xml_root_name(text);
    if (root == "net") return MapFormat::sumo_net;
    if (root == "ArgoverseVectorMap") return MapFormat::argoverse1;
    if (root.empty())
      throw InputError(source, std::nullopt,
                       "XML without a root element (the declaration, DOCTYPE or a comment is not closed, or no "
                       "element follows it): not a map");
    throw InputError(source, std::nullopt,
                     fmt::format("XML root element <{}> is neither <net> (SUMO) nor <ArgoverseVectorMap> (Argoverse 1)",
                                 root.substr(0, 80)));  // main escapes control bytes
  }
  if (text.front() == '{' && json_has_lane_segments(text)) return MapFormat::argoverse2;
  throw InputError(source, std::nullopt,
                   "unknown map format: neither SUMO/Argoverse 1 XML nor Argoverse 2 JSON with \"lane_segments\"");
}

}  // namespace

void detail::check_map_head(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return;                // a pipe is read once, by read_file
  if (std::filesystem::file_size(path, error) > kMaxInputFileBytes) return;  // read_file refuses it by its size
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // read_file reports why it cannot be read
  constexpr std::size_t head_bytes = std::size_t{64} << 10;
  std::string head(head_bytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (const std::size_t nul = head.find('\0'); nul != std::string::npos)
    throw InputError(path.string(), std::nullopt,
                     fmt::format("a NUL byte at byte {}: binary data, not a map (XML or JSON text)", nul));
  std::string_view text(head);
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // UTF-8 byte order mark
  const std::size_t first = text.find_first_not_of(" \t\r\n\f\v");
  if (first == std::string_view::npos) {
    if (head.size() == head_bytes)
      throw InputError(path.string(), std::nullopt, "64 KiB of white space: not a map (XML or JSON text)");
    return;  // an empty or blank file: detect_format says so
  }
  if (text[first] != '<' && text[first] != '{')  // what detect_format would say, without reading the whole file
    throw InputError(path.string(), std::nullopt,
                     "unknown map format: neither SUMO/Argoverse 1 XML nor Argoverse 2 JSON with \"lane_segments\"");
}

std::string argoverse_city_from_filename(const std::filesystem::path& path) {
  static const std::regex argoverse1(R"(pruned_argoverse_([A-Za-z]+)_\d+_vector_map\.xml)");
  static const std::regex argoverse2(R"(log_map_archive_.*____([A-Za-z]+)_city_\d+\.json)");
  const std::string name = path.filename().string();
  std::smatch match;
  if (std::regex_match(name, match, argoverse1) || std::regex_match(name, match, argoverse2)) return match[1].str();
  return {};
}

MapFormat detect_map_format(const std::filesystem::path& path) {
  detail::check_map_head(path);
  return detect_format(read_file(path), path.string());
}

LoadedMap read_map(const std::filesystem::path& path, const MapReadOptions& options) {
  detail::check_map_head(path);
  std::string text = read_file(path);
  const std::string source = path.string();
  const MapFormat format = detect_format(text, source);
  switch (format) {
    case MapFormat::sumo_net:  // the reader takes the text over: parsed in place, freed before the graph is built
      return {format, "", detail::parse_sumo_net_text(std::move(text), source, options)};
    case MapFormat::argoverse1:
      return {format, argoverse_city_from_filename(path), parse_argoverse1_xml(text, source, options)};
    case MapFormat::argoverse2:
      return {format, argoverse_city_from_filename(path), parse_argoverse2_json(text, source, options)};
  }
  throw InputError(source, std::nullopt, "unknown map format");
}

}  // namespace actseq::map
