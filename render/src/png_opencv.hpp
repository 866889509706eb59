// cv::Mat to PNG file, for render's drawing code (private to render/src, like OpenCV itself).
#pragma once

#include <fmt/format.h>

#include <filesystem>
#include <opencv2/core.hpp>

#include "actseq/core/error.hpp"
#include "actseq/render/png.hpp"

namespace actseq::render::png {

// Writes an 8-bit gray, BGR or BGRA image (a sub-image too: rows step[0] bytes apart) atomically as a PNG;
// ConfigError naming `path` for any other depth or shape.
inline void save_mat(const cv::Mat& image, const std::filesystem::path& path) {
  if (image.depth() != CV_8U || image.dims != 2)
    throw ConfigError(fmt::format("cannot write {}: a {}-dimensional OpenCV image of depth {} (8-bit only)",
                                  path.string(), image.dims, image.depth()));
  save({image.data, image.cols, image.rows, image.channels(), image.step[0], ChannelOrder::bgr}, path);
}

}  // namespace actseq::render::png
