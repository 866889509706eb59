#include "actseq/render/canvas.hpp"

#include <fmt/format.h>

#include <cmath>

#include "actseq/core/error.hpp"
#include "actseq/render/png.hpp"
#include "opencv_view.hpp"

namespace actseq::render {

void CanvasOptions::validate() const {
  if (margin_px < 0) throw ConfigError(fmt::format("canvas margin must be >= 0 px, got {}", margin_px));
  if (max_side_px < 1) throw ConfigError(fmt::format("canvas max side must be >= 1 px, got {}", max_side_px));
}

Canvas::Canvas(int width_px, int height_px, geometry::Point world_top_left, double pixels_per_metre, Colour background)
    : width_px_(width_px),
      height_px_(height_px),
      bgr_(static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px) * 3),
      world_top_left_(std::move(world_top_left)),
      pixels_per_metre_(pixels_per_metre),
      background_(background) {
  fill(background);
}

Canvas Canvas::at_resolution(const geometry::BoundingBox& world, double pixels_per_metre,
                             const CanvasOptions& options) {
  options.validate();
  if (world.empty() || !world.min.allFinite() || !world.max.allFinite())
    throw ConfigError("cannot make a canvas for an empty or non-finite world box");
  if (!std::isfinite(pixels_per_metre) || pixels_per_metre <= 0)
    throw ConfigError(fmt::format("pixels per metre must be a positive number, got {}", pixels_per_metre));
  const geometry::Point extent_m = world.max - world.min;
  const double width = std::ceil(extent_m.x() * pixels_per_metre) + 2.0 * options.margin_px;
  const double height = std::ceil(extent_m.y() * pixels_per_metre) + 2.0 * options.margin_px;
  if (width > options.max_side_px || height > options.max_side_px) {
    throw ConfigError(
        fmt::format("image would be {:.0f} x {:.0f} px, more than the limit of {} px per side: "
                    "use a smaller area or resolution",
                    width, height, options.max_side_px));
  }
  const int columns = std::max(1, static_cast<int>(width));
  const int rows = std::max(1, static_cast<int>(height));
  const double margin_m = options.margin_px / pixels_per_metre;
  const geometry::Point top_left(world.min.x() - margin_m, world.max.y() + margin_m);
  return Canvas(columns, rows, top_left, pixels_per_metre, options.background);
}

Canvas Canvas::fitting(const geometry::BoundingBox& world, int longest_side_px, const CanvasOptions& options) {
  options.validate();
  if (world.empty() || !world.min.allFinite() || !world.max.allFinite())
    throw ConfigError("cannot make a canvas for an empty or non-finite world box");
  const int drawable_px = longest_side_px - 2 * options.margin_px;
  if (drawable_px < 1) {
    throw ConfigError(
        fmt::format("image side of {} px leaves no room inside the {} px margins", longest_side_px, options.margin_px));
  }
  // A single point or a straight axis-aligned lane has a zero extent: give it a metre so the scale is finite.
  const double longest_extent_m = std::max({world.max.x() - world.min.x(), world.max.y() - world.min.y(), 1.0});
  // The 1e-9 keeps ceil() in at_resolution from rounding the longest side one pixel over.
  const double pixels_per_metre = drawable_px / longest_extent_m * (1.0 - 1e-9);
  CanvasOptions fitted = options;
  fitted.max_side_px = std::max(options.max_side_px, longest_side_px);
  return at_resolution(world, pixels_per_metre, fitted);
}

Canvas Canvas::clone() const {
  Canvas copy(width_px_, height_px_, world_top_left_, pixels_per_metre_, background_);
  copy.bgr_ = bgr_;
  return copy;
}

PixelPoint Canvas::to_pixel(const geometry::Point& world) const {
  return {(world.x() - world_top_left_.x()) * pixels_per_metre_, (world_top_left_.y() - world.y()) * pixels_per_metre_};
}

geometry::Point Canvas::to_world(const PixelPoint& pixel) const {
  return {world_top_left_.x() + pixel.x / pixels_per_metre_, world_top_left_.y() - pixel.y / pixels_per_metre_};
}

geometry::BoundingBox Canvas::visible_world() const {
  geometry::BoundingBox box;
  box.extend(to_world({0.0, 0.0}));
  box.extend(to_world({static_cast<double>(width_px()), static_cast<double>(height_px())}));
  return box;
}

Colour Canvas::pixel(int column, int row) const {
  const std::uint8_t* bgr = &bgr_[(static_cast<std::size_t>(row) * width_px_ + column) * 3];
  return {bgr[2], bgr[1], bgr[0]};
}

void Canvas::set_pixel(int column, int row, Colour colour) {
  std::uint8_t* bgr = &bgr_[(static_cast<std::size_t>(row) * width_px_ + column) * 3];
  bgr[0] = colour.b;
  bgr[1] = colour.g;
  bgr[2] = colour.r;
}

void Canvas::fill(Colour colour) {
  for (std::size_t i = 0; i < bgr_.size(); i += 3) {
    bgr_[i] = colour.b;
    bgr_[i + 1] = colour.g;
    bgr_[i + 2] = colour.r;
  }
}

namespace {

png::ImageView png_view(const Canvas& canvas) {
  return {canvas.bgr_bytes().data(),
          canvas.width_px(),
          canvas.height_px(),
          3,
          static_cast<std::size_t>(canvas.width_px()) * 3,
          png::ChannelOrder::bgr};
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Canvas& canvas) { return png::encode(png_view(canvas)); }

void save_png(const Canvas& canvas, const std::filesystem::path& path) { png::save(png_view(canvas), path); }

}  // namespace actseq::render
