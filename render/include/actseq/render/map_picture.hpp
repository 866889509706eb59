// `actseq map render`: a map file's lane graph drawn into a PNG, whole or a box of it, at a size or a resolution.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>

#include "actseq/map/geometry.hpp"

namespace actseq::render {

inline constexpr int kMaxImageSidePx = 16384;  // 16384^2 x 3 bytes = 768 MiB: the largest picture worth drawing
inline constexpr double kMaxPixelsPerMetre = 1000.0;

struct MapPictureRequest {
  std::filesystem::path map;                  // any format map::read_map reads
  std::filesystem::path out;                  // PNG, written atomically
  std::optional<geometry::BoundingBox> area;  // default: the whole map
  std::optional<double> pixels_per_metre;     // default: fit the longest side to max_side_px
  int max_side_px = 2000;
  bool lane_ids = false;  // each lane's external id at its midpoint

  void validate() const;  // ConfigError naming --px-per-m or --max-side
};

struct MapPicture {
  int width_px = 0;
  int height_px = 0;
  double metres_per_pixel = 0;
  std::size_t lanes_drawn = 0;  // those whose bounds meet the picture
  std::size_t lanes = 0;        // in the map
};

// Checks the request and the paths (the picture may not replace the map) before reading the map; InputError for a
// map without lanes.
MapPicture draw_map_file(const MapPictureRequest& request);

}  // namespace actseq::render
