#include "actseq/render/png.hpp"

#include <fmt/format.h>
#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <cstdio>
#include <new>
#include <string>
#include <string_view>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"

namespace actseq::render::png {

namespace {

// libpng's last error message, filled by on_libpng_error before it jumps back to encode_rows.
struct LibpngFailure {
  char message[256] = "libpng failed without a message";
};

// libpng reports an error by calling this, which must not return: it keeps the message and longjmps back to the
// setjmp in encode_rows (the frames it skips are libpng's and trivially destructible ones of this file).
[[noreturn]] void on_libpng_error(png_structp png, png_const_charp message) {
  auto* failure = static_cast<LibpngFailure*>(png_get_error_ptr(png));
  std::snprintf(failure->message, sizeof failure->message, "%s", message != nullptr ? message : "(no message)");
  png_longjmp(png, 1);
}

// Warnings (none are expected when writing 8-bit images) would go to stderr by default: they are dropped.
void on_libpng_warning(png_structp /*png*/, png_const_charp /*message*/) {}

bool append_bytes(std::vector<std::uint8_t>& bytes, const std::uint8_t* data, std::size_t length) noexcept {
  try {
    bytes.insert(bytes.end(), data, data + length);
    return true;
  } catch (const std::bad_alloc&) {
    return false;
  }
}

// libpng's write callback: appends to the vector behind io_ptr. Out of memory becomes a libpng error, since a C++
// exception must not unwind through libpng's C frames.
void append_to_vector(png_structp png, png_bytep data, png_size_t length) {
  if (!append_bytes(*static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png)), data, length))
    png_error(png, "out of memory for the PNG bytes");
}

void flush_nothing(png_structp /*png*/) {}  // without it libpng would fflush() io_ptr as a FILE*

int colour_type_of(int channels) {
  switch (channels) {
    case 1:
      return PNG_COLOR_TYPE_GRAY;
    case 3:
      return PNG_COLOR_TYPE_RGB;
    default:
      return PNG_COLOR_TYPE_RGB_ALPHA;
  }
}

// Runs libpng over a validated view; false with `failure` filled when libpng reports an error. libpng reports by
// longjmp back into this function, which skips destructors: its locals are all trivially destructible, and the
// vector it fills lives in the caller.
bool encode_rows(const ImageView& image, std::vector<std::uint8_t>& bytes, LibpngFailure& failure) noexcept {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &failure, on_libpng_error, on_libpng_warning);
  if (png == nullptr) {
    std::snprintf(failure.message, sizeof failure.message, "%s", "cannot allocate libpng's write structure");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(failure.message, sizeof failure.message, "%s", "cannot allocate libpng's info structure");
    return false;
  }
  // png and info are not changed between here and any longjmp, so they need not be volatile.
  if (setjmp(png_jmpbuf(png))) {  // libpng reports errors by longjmp to here
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &bytes, append_to_vector, flush_nothing);
  // OpenCV's default PNG settings: fast zlib level, one cheap filter, run-length matching (flat-colour drawings).
  png_set_compression_level(png, Z_BEST_SPEED);
  png_set_compression_strategy(png, Z_RLE);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width_px), static_cast<png_uint_32>(image.height_px), 8,
               colour_type_of(image.channels), PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (image.order == ChannelOrder::bgr && image.channels >= 3) png_set_bgr(png);
  for (int row = 0; row < image.height_px; ++row)
    png_write_row(png, image.pixels + static_cast<std::size_t>(row) * image.row_stride_bytes);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// encode() with `what` (the image or the file it is for) named in the error.
std::vector<std::uint8_t> encode_named(const ImageView& image, const std::string& what) {
  image.validate();
  std::vector<std::uint8_t> bytes;
  LibpngFailure failure;
  if (!encode_rows(image, bytes, failure))
    throw ExternalError(fmt::format("libpng could not encode {}: {}", what, failure.message));
  return bytes;
}

}  // namespace

void ImageView::validate() const {
  if (pixels == nullptr) throw ConfigError("PNG image has no pixels");
  if (width_px < 1 || height_px < 1 || width_px > kMaxSidePx || height_px > kMaxSidePx) {
    throw ConfigError(
        fmt::format("PNG image of {} x {} px: each side must be 1 to {} px", width_px, height_px, kMaxSidePx));
  }
  if (channels != 1 && channels != 3 && channels != 4) {
    throw ConfigError(
        fmt::format("PNG image with {} channels: only 1 (gray), 3 (colour) or 4 (colour and alpha)", channels));
  }
  const std::size_t row_bytes = static_cast<std::size_t>(width_px) * static_cast<std::size_t>(channels);
  if (row_stride_bytes < row_bytes) {
    throw ConfigError(fmt::format("PNG image rows {} bytes apart, shorter than a row of {} px x {} channels",
                                  row_stride_bytes, width_px, channels));
  }
}

std::vector<std::uint8_t> encode(const ImageView& image) {
  return encode_named(image, fmt::format("a {} x {} px image", image.width_px, image.height_px));
}

void save(const ImageView& image, const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = encode_named(image, path.string());
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace actseq::render::png
