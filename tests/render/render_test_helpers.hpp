// Pixel probes shared by the render tests: antialiased strokes blend at their edges, so probes allow a tolerance.
#pragma once

#include <cstdlib>
#include <opencv2/core.hpp>

#include "actseq/render/canvas.hpp"

namespace actseq::render::test {

inline int colour_distance(Colour a, Colour b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

// True if some pixel within `radius_px` of the world point is within `tolerance` (sum over channels) of `colour`.
inline bool has_colour_near(const Canvas& canvas, const geometry::Point& world, Colour colour, int radius_px = 1,
                            int tolerance = 24) {
  const PixelPoint centre = canvas.to_pixel(world);
  for (int dy = -radius_px; dy <= radius_px; ++dy)
    for (int dx = -radius_px; dx <= radius_px; ++dx) {
      const int column = static_cast<int>(centre.x) + dx;
      const int row = static_cast<int>(centre.y) + dy;
      if (column < 0 || row < 0 || column >= canvas.width_px() || row >= canvas.height_px()) continue;
      if (colour_distance(canvas.pixel(column, row), colour) <= tolerance) return true;
    }
  return false;
}

inline Colour colour_at(const Canvas& canvas, const geometry::Point& world) {
  const PixelPoint p = canvas.to_pixel(world);
  return canvas.pixel(static_cast<int>(p.x), static_cast<int>(p.y));
}

// The canvas's pixels as an OpenCV image (a copy), for whole-image comparisons.
inline cv::Mat image_of(const Canvas& canvas) {
  return cv::Mat(canvas.height_px(), canvas.width_px(), CV_8UC3, const_cast<std::uint8_t*>(canvas.bgr_bytes().data()))
      .clone();
}
inline cv::Scalar bgr(Colour c) {
  return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)};
}

inline geometry::BoundingBox box(double x0, double y0, double x1, double y1) {
  geometry::BoundingBox b;
  b.extend(geometry::Point(x0, y0));
  b.extend(geometry::Point(x1, y1));
  return b;
}

}  // namespace actseq::render::test
