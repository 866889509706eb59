// Argoverse 1 forecasting CSV (TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME): reader and writer.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "actseq/data/track.hpp"

namespace actseq::data {

// Limits of a row's numbers: X and Y in metres (as the lane graph's), TIMESTAMP in seconds.
inline constexpr double max_abs_coordinate_m = 1e9;
inline constexpr double max_abs_timestamp_s = 1e10;

// Columns in any order (extra columns ignored); content strict: every malformed row is an InputError naming
// file and line (bad number, NaN/inf, |X| or |Y| over max_abs_coordinate_m, |TIMESTAMP| over max_abs_timestamp_s,
// unknown OBJECT_TYPE, a second AGENT track, duplicated (TRACK_ID, TIMESTAMP), non-increasing timestamps within a
// track, mixed CITY_NAME, empty file, missing column). Tracks keep first-appearance order. The file is read in
// pieces: memory holds the tracks, not the text. A big regular file is parsed on the threads of the current TBB task
// arena (the result and every error are those of the serial read).
Scene read_argoverse_csv(const std::filesystem::path& path);
Scene parse_argoverse_csv(std::string_view text, const std::string& source);

namespace detail {
// read_argoverse_csv's parallel path, for tests: pieces of `piece_bytes` parsed in parallel and merged in file order.
// std::nullopt for anything but a plainly well-formed file (a malformed row, a blank line, a line longer than a
// piece, a file it cannot read): the serial reader then says what is wrong, exactly as for a small file.
std::optional<Scene> read_argoverse_csv_in_pieces(const std::filesystem::path& path, std::size_t piece_bytes);
}  // namespace detail

// Rows sorted by timestamp then track order, as Argoverse files are; written atomically.
void write_argoverse_csv(const Scene& scene, const std::filesystem::path& path);
std::string format_argoverse_csv(const Scene& scene);

}  // namespace actseq::data
