// A raster image with a world -> pixel transform: maps and tracks are drawn in metres and saved as PNG.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "actseq/map/geometry.hpp"

namespace actseq::render {

struct Colour {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend bool operator==(const Colour&, const Colour&) = default;
};

// Okabe-Ito colours (distinguishable with colour-vision deficiencies) plus greys.
namespace palette {
inline constexpr Colour white{255, 255, 255};
inline constexpr Colour black{0, 0, 0};
inline constexpr Colour paper{250, 250, 247};
inline constexpr Colour light_grey{226, 226, 222};
inline constexpr Colour mid_grey{150, 150, 150};
inline constexpr Colour dark_grey{70, 70, 70};
inline constexpr Colour orange{230, 159, 0};
inline constexpr Colour sky_blue{86, 180, 233};
inline constexpr Colour bluish_green{0, 158, 115};
inline constexpr Colour yellow{240, 228, 66};
inline constexpr Colour blue{0, 114, 178};
inline constexpr Colour vermillion{213, 94, 0};
inline constexpr Colour reddish_purple{204, 121, 167};
}  // namespace palette

// A position in the image, in pixels: x is the column, y the row (both grow from the top-left corner).
struct PixelPoint {
  double x = 0;
  double y = 0;
};

struct PixelSize {
  int width = 0;
  int height = 0;
  friend bool operator==(const PixelSize&, const PixelSize&) = default;
};

struct CanvasOptions {
  int margin_px = 24;       // empty border around the world box (room for legends, round line caps)
  int max_side_px = 16384;  // refuse images larger than this on either side
  Colour background = palette::paper;
  void validate() const;  // throws ConfigError
};

// World x grows right and y grows up; image columns grow right and rows grow down.
class Canvas {
 public:
  // `world` at `pixels_per_metre`. Throws ConfigError for an empty box, a non-positive or non-finite
  // resolution, or an image larger than options.max_side_px.
  static Canvas at_resolution(const geometry::BoundingBox& world, double pixels_per_metre,
                              const CanvasOptions& options = {});
  // The finest resolution at which `world` plus margins fits `longest_side_px` on its longest side.
  static Canvas fitting(const geometry::BoundingBox& world, int longest_side_px, const CanvasOptions& options = {});

  Canvas(Canvas&&) = default;
  Canvas& operator=(Canvas&&) = default;
  Canvas(const Canvas&) = delete;  // images are large: clone() says a copy is meant
  Canvas& operator=(const Canvas&) = delete;
  Canvas clone() const;

  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }
  double pixels_per_metre() const { return pixels_per_metre_; }
  double metres_per_pixel() const { return 1.0 / pixels_per_metre_; }
  Colour background() const { return background_; }

  PixelPoint to_pixel(const geometry::Point& world) const;
  geometry::Point to_world(const PixelPoint& pixel) const;
  // The world area the whole image shows, margins included.
  geometry::BoundingBox visible_world() const;
  Colour pixel(int column, int row) const;  // colour at an image position (tests, probes)
  void set_pixel(int column, int row, Colour colour);
  void fill(Colour colour);

  // The pixels, rows top to bottom without padding, 3 bytes per pixel in blue, green, red order (OpenCV's).
  std::span<std::uint8_t> bgr_bytes() { return bgr_; }
  std::span<const std::uint8_t> bgr_bytes() const { return bgr_; }

 private:
  Canvas(int width_px, int height_px, geometry::Point world_top_left, double pixels_per_metre, Colour background);

  int width_px_ = 0;
  int height_px_ = 0;
  std::vector<std::uint8_t> bgr_;   // width_px_ x height_px_ x 3
  geometry::Point world_top_left_;  // world coordinates of pixel (0, 0)
  double pixels_per_metre_ = 1.0;
  Colour background_;
};

// PNG bytes of the image (libpng, render::png::encode: the same bytes for the same pixels); ExternalError if libpng
// fails.
std::vector<std::uint8_t> encode_png(const Canvas& canvas);
// Encodes, then writes atomically (temp file + rename): a killed run leaves no half PNG.
void save_png(const Canvas& canvas, const std::filesystem::path& path);

}  // namespace actseq::render
