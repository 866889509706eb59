// PNG encoding of 8-bit pixel buffers with libpng, so that render need not link OpenCV's imgcodecs (which loads GDAL
// and ~110 more shared libraries into every process that links it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace actseq::render::png {

// Order of the colour channels in memory; alpha, when there is one, comes last either way.
enum class ChannelOrder {
  rgb,
  bgr,  // blue first, as OpenCV keeps pixels (CV_8UC3 is BGR, CV_8UC4 is BGRA)
};

// Largest width or height encoded: libpng's own default limit, beyond which its readers refuse the file.
inline constexpr int kMaxSidePx = 1'000'000;

// A read-only view of 8-bit pixels, row after row from the top: `channels` is 1 (gray), 3 (colour) or 4 (colour and
// alpha); rows start `row_stride_bytes` apart, at least width_px * channels (more for a sub-image of a larger one).
struct ImageView {
  const std::uint8_t* pixels = nullptr;
  int width_px = 0;
  int height_px = 0;
  int channels = 3;
  std::size_t row_stride_bytes = 0;
  ChannelOrder order = ChannelOrder::bgr;

  // ConfigError naming the problem: no pixels, a side outside 1..kMaxSidePx, 2 or 5+ channels, rows overlapping.
  void validate() const;
};

// The PNG file's bytes: deterministic (no time chunk, the same bytes for the same pixels), tuned for speed like
// OpenCV's default (zlib level 1, "sub" filter, run-length strategy). ConfigError for an invalid view, ExternalError
// with libpng's message when libpng fails.
std::vector<std::uint8_t> encode(const ImageView& image);

// encode() written atomically to `path` (write_file_atomically: IoError naming the path when it cannot be written).
void save(const ImageView& image, const std::filesystem::path& path);

}  // namespace actseq::render::png
