// Argoverse 1 forecasting CSV (TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME): reader and writer.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "actseq/data/track.hpp"

namespace actseq::data {

// Columns in any order (extra columns ignored); content strict: every malformed row is an InputError naming
// file and line (bad number, NaN/inf, unknown OBJECT_TYPE, duplicated (TRACK_ID, TIMESTAMP), non-increasing
// timestamps within a track, mixed CITY_NAME, empty file, missing column). Tracks keep first-appearance order.
Scene read_argoverse_csv(const std::filesystem::path& path);
Scene parse_argoverse_csv(std::string_view text, const std::string& source);

// Rows sorted by timestamp then track order, as Argoverse files are; written atomically.
void write_argoverse_csv(const Scene& scene, const std::filesystem::path& path);
std::string format_argoverse_csv(const Scene& scene);

}  // namespace actseq::data
