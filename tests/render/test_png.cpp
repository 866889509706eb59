// actseq::render::png::encode read back with libpng's own decoder: exact pixels, channel order, strides, determinism,
// limits.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <png.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/render/png.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::render::png {
namespace {

using ::testing::HasSubstr;

// A PNG decoded by libpng's simplified reader: the file's own format and the pixels in `wanted` format.
struct Decoded {
  int width_px = 0;
  int height_px = 0;
  png_uint_32 file_format = 0;  // PNG_FORMAT_FLAG_COLOR / _ALPHA as stored in the file
  std::vector<std::uint8_t> pixels;
};

Decoded decode(const std::vector<std::uint8_t>& bytes, png_uint_32 wanted) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()) == 0)
    throw std::runtime_error(std::string("not a PNG: ") + image.message);
  Decoded out{static_cast<int>(image.width), static_cast<int>(image.height), image.format, {}};
  image.format = wanted;
  out.pixels.resize(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, out.pixels.data(), 0, nullptr) == 0)
    throw std::runtime_error(std::string("cannot decode: ") + image.message);
  return out;
}

// Rows of `row` pixel bytes each followed by `padding` bytes of 0xEE that must not reach the file.
struct PaddedImage {
  std::vector<std::uint8_t> bytes;
  std::size_t stride = 0;
};

PaddedImage padded(const std::vector<std::vector<std::uint8_t>>& rows, std::size_t padding) {
  PaddedImage image;
  image.stride = rows.front().size() + padding;
  for (const auto& row : rows) {
    image.bytes.insert(image.bytes.end(), row.begin(), row.end());
    image.bytes.insert(image.bytes.end(), padding, 0xEE);
  }
  return image;
}

TEST(Png, BgrPixelsComeBackExactlyAndInTheirColours) {
  // 3 x 2 px, BGR as OpenCV keeps it: blue, green, red / white, black, (1,2,3); rows padded to 13 bytes.
  const PaddedImage bgr = padded({{255, 0, 0, 0, 255, 0, 0, 0, 255}, {255, 255, 255, 0, 0, 0, 1, 2, 3}}, 4);
  const std::vector<std::uint8_t> bytes = encode({bgr.bytes.data(), 3, 2, 3, bgr.stride, ChannelOrder::bgr});

  const Decoded back = decode(bytes, PNG_FORMAT_RGB);
  EXPECT_EQ(back.width_px, 3);
  EXPECT_EQ(back.height_px, 2);
  EXPECT_EQ(back.file_format, static_cast<png_uint_32>(PNG_FORMAT_RGB));  // colour, no alpha
  // Read as RGB: the blue pixel is (0, 0, 255), not red; the padding bytes are nowhere.
  EXPECT_EQ(back.pixels, (std::vector<std::uint8_t>{0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 0, 0, 0, 3, 2, 1}));
}

TEST(Png, RgbOrderIsWrittenAsGiven) {
  const std::vector<std::uint8_t> rgb = {10, 20, 30, 200, 100, 50};
  const Decoded back = decode(encode({rgb.data(), 2, 1, 3, 6, ChannelOrder::rgb}), PNG_FORMAT_RGB);
  EXPECT_EQ(back.pixels, rgb);
}

TEST(Png, GrayStaysOneChannel) {
  const PaddedImage gray = padded({{0, 128, 255}, {7, 8, 9}, {250, 1, 64}}, 5);
  const std::vector<std::uint8_t> bytes = encode({gray.bytes.data(), 3, 3, 1, gray.stride, ChannelOrder::bgr});
  const Decoded back = decode(bytes, PNG_FORMAT_GRAY);
  EXPECT_EQ(back.file_format, static_cast<png_uint_32>(PNG_FORMAT_GRAY));
  EXPECT_EQ(back.pixels, (std::vector<std::uint8_t>{0, 128, 255, 7, 8, 9, 250, 1, 64}));
}

TEST(Png, BgraKeepsAlphaLastAndSwapsOnlyTheColours) {
  // Pure blue, half transparent; red, opaque; rows padded to 11 bytes.
  const PaddedImage bgra = padded({{255, 0, 0, 128, 0, 0, 255, 255}}, 3);
  const std::vector<std::uint8_t> bytes = encode({bgra.bytes.data(), 2, 1, 4, bgra.stride, ChannelOrder::bgr});
  const Decoded back = decode(bytes, PNG_FORMAT_RGBA);
  EXPECT_EQ(back.file_format, static_cast<png_uint_32>(PNG_FORMAT_RGBA));
  EXPECT_EQ(back.pixels, (std::vector<std::uint8_t>{0, 0, 255, 128, 255, 0, 0, 255}));
}

TEST(Png, ALargeImageRoundTripsThroughManyWrites) {
  // 640 x 480 noisy BGR: compressed output spans many of libpng's write callbacks.
  constexpr int kWidth = 640, kHeight = 480;
  std::vector<std::uint8_t> bgr(static_cast<std::size_t>(kWidth) * kHeight * 3);
  std::uint32_t state = 12345;
  for (std::uint8_t& b : bgr) {
    state = state * 1664525U + 1013904223U;  // Numerical Recipes' LCG: fixed pseudo-random bytes
    b = static_cast<std::uint8_t>(state >> 24);
  }
  const std::vector<std::uint8_t> bytes = encode({bgr.data(), kWidth, kHeight, 3, kWidth * 3, ChannelOrder::bgr});
  EXPECT_GT(bytes.size(), 100'000U);  // noise does not compress
  EXPECT_EQ(decode(bytes, PNG_FORMAT_BGR).pixels, bgr);
}

TEST(Png, SamePixelsGiveTheSameBytesWhateverThePadding) {
  const PaddedImage narrow = padded({{1, 2, 3, 4, 5, 6}, {7, 8, 9, 10, 11, 12}}, 0);
  const PaddedImage wide = padded({{1, 2, 3, 4, 5, 6}, {7, 8, 9, 10, 11, 12}}, 10);  // the same pixels, 0xEE after
  const std::vector<std::uint8_t> first = encode({narrow.bytes.data(), 2, 2, 3, narrow.stride, ChannelOrder::bgr});
  const std::vector<std::uint8_t> again = encode({narrow.bytes.data(), 2, 2, 3, narrow.stride, ChannelOrder::bgr});
  const std::vector<std::uint8_t> strided = encode({wide.bytes.data(), 2, 2, 3, wide.stride, ChannelOrder::bgr});
  EXPECT_EQ(first, again);
  EXPECT_EQ(first, strided);
  const std::string text(first.begin(), first.end());
  EXPECT_EQ(text.find("tIME"), std::string::npos);  // no time stamp that would change the bytes run to run
}

TEST(Png, InvalidImagesAreRefusedWithTheReason) {
  const std::vector<std::uint8_t> pixels(64, 0);
  const auto message_of = [](const ImageView& image) {
    try {
      encode(image);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(message_of({pixels.data(), 0, 4, 3, 12, ChannelOrder::bgr}), HasSubstr("0 x 4 px"));
  EXPECT_THAT(message_of({pixels.data(), 4, -1, 3, 12, ChannelOrder::bgr}), HasSubstr("4 x -1 px"));
  EXPECT_THAT(message_of({pixels.data(), kMaxSidePx + 1, 1, 1, 64, ChannelOrder::bgr}), HasSubstr("1 to 1000000 px"));
  EXPECT_THAT(message_of({pixels.data(), 2, 2, 2, 4, ChannelOrder::bgr}), HasSubstr("2 channels"));
  EXPECT_THAT(message_of({pixels.data(), 4, 2, 3, 11, ChannelOrder::bgr}), HasSubstr("rows 11 bytes apart"));
  EXPECT_THAT(message_of({nullptr, 2, 2, 3, 6, ChannelOrder::bgr}), HasSubstr("no pixels"));
  EXPECT_EQ(message_of({pixels.data(), 4, 2, 3, 12, ChannelOrder::bgr}), "accepted");  // the same, valid
}

TEST(Png, SaveWritesTheEncodedBytesOrNamesThePath) {
  const test::ScratchDir dir("png");
  const std::vector<std::uint8_t> gray = {0, 50, 100, 150};
  const ImageView image{gray.data(), 2, 2, 1, 2, ChannelOrder::bgr};
  save(image, dir / "gray.png");
  const std::vector<std::uint8_t> expected = encode(image);
  EXPECT_EQ(read_file(dir / "gray.png"), std::string(expected.begin(), expected.end()));
  try {
    save(image, "/proc/actseq_cannot_write_here/x.png");
    ADD_FAILURE() << "saved into /proc";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/proc/actseq_cannot_write_here/x.png"));
  }
}

}  // namespace
}  // namespace actseq::render::png
