// OpenCV views of render's plain types, for the drawing code in render/src (OpenCV stays out of the public headers).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "actseq/render/canvas.hpp"

namespace actseq::render::detail {

inline cv::Scalar bgr(Colour c) {
  return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)};
}

inline cv::Point2d to_cv(const PixelPoint& p) { return {p.x, p.y}; }
inline PixelPoint from_cv(const cv::Point2d& p) { return {p.x, p.y}; }
inline cv::Size to_cv(const PixelSize& s) { return {s.width, s.height}; }
inline PixelSize from_cv(const cv::Size& s) { return {s.width, s.height}; }

// A CV_8UC3 header over the canvas's pixels (no copy): drawing on it draws on the canvas.
inline cv::Mat image_of(Canvas& canvas) {
  return cv::Mat(canvas.height_px(), canvas.width_px(), CV_8UC3, canvas.bgr_bytes().data());
}
// Read-only use only (cv::Mat has no const view of foreign pixels).
inline const cv::Mat image_of(const Canvas& canvas) {
  return cv::Mat(canvas.height_px(), canvas.width_px(), CV_8UC3, const_cast<std::uint8_t*>(canvas.bgr_bytes().data()));
}

}  // namespace actseq::render::detail
