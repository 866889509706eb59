#include "actseq/render/map_picture.hpp"

#include <fmt/format.h>

#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/render/canvas.hpp"
#include "actseq/render/lane_graph_drawing.hpp"

namespace actseq::render {

void MapPictureRequest::validate() const {
  if (pixels_per_metre && !(*pixels_per_metre > 0))
    throw ConfigError(fmt::format("--px-per-m must be positive, got {}", *pixels_per_metre));
  if (max_side_px < 100) throw ConfigError(fmt::format("--max-side must be >= 100 px, got {}", max_side_px));
  if (max_side_px > kMaxImageSidePx)
    throw ConfigError(fmt::format("--max-side must be <= {} px, got {}", kMaxImageSidePx, max_side_px));
  if (pixels_per_metre && *pixels_per_metre > kMaxPixelsPerMetre)
    throw ConfigError(fmt::format("--px-per-m must be <= {}, got {}", kMaxPixelsPerMetre, *pixels_per_metre));
}

MapPicture draw_map_file(const MapPictureRequest& request) {
  request.validate();  // before the (possibly long) map read
  IoPaths().input_file("MAP", request.map).output_file("--out", request.out).check();
  const map::LoadedMap loaded = map::read_map(request.map);
  if (loaded.graph.empty()) throw InputError(request.map.string(), std::nullopt, "the map has no lanes to draw");
  const geometry::BoundingBox world = request.area ? *request.area : loaded.graph.bounds();
  Canvas canvas = request.pixels_per_metre ? Canvas::at_resolution(world, *request.pixels_per_metre)
                                           : Canvas::fitting(world, request.max_side_px);
  LaneGraphStyle style;
  style.draw_lane_ids = request.lane_ids;
  style.legend_title = request.map.filename().string();
  MapPicture picture;
  picture.lanes_drawn = draw_lane_graph(canvas, loaded.graph, style);
  save_png(canvas, request.out);
  picture.width_px = canvas.width_px();
  picture.height_px = canvas.height_px();
  picture.metres_per_pixel = canvas.metres_per_pixel();
  picture.lanes = loaded.graph.size();
  return picture;
}

}  // namespace actseq::render
