// The replay PNG decoder: every filter type, each supported format, damaged files, no allocation.
#include <gtest/gtest.h>

#include <cstring>

#include "png_decoder.h"
#include "png_test_writer.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::hal::replay {
namespace {

const std::uint8_t* bytes(const std::string& s) { return reinterpret_cast<const std::uint8_t*>(s.data()); }

std::vector<int> gradient(int w, int h, int channels, int mod) {
  std::vector<int> v;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c) v.push_back((x * 7 + y * 13 + c * 50 + x * y) % mod);
  return v;
}

TEST(ReplayPngDecoder, Gray8AllFiltersRoundTrip) {
  const int w = 37, h = 11;
  const auto samples = gradient(w, h, 1, 256);
  const std::string png = test::png_bytes(w, h, 8, 0, samples, 20);
  PngDecoder dec;
  ASSERT_TRUE(dec.init(static_cast<std::size_t>(h) * (w + 1)));
  ImageBuffer img(w, h, PixelFormat::kMono8);
  ASSERT_EQ(dec.decode(bytes(png), png.size(), img.view()), nullptr);
  for (int i = 0; i < w * h; ++i) ASSERT_EQ(img.view().data[i], samples[static_cast<std::size_t>(i)]) << i;
}

TEST(ReplayPngDecoder, RgbaBecomesBgrAndGray16BecomesHostOrder) {
  const int w = 9, h = 6;
  const auto rgba = gradient(w, h, 4, 256);
  const std::string png = test::png_bytes(w, h, 8, 6, rgba);
  PngDecoder dec;
  ASSERT_TRUE(dec.init(static_cast<std::size_t>(h) * (4 * w + 1)));
  ImageBuffer bgr(w, h, PixelFormat::kBgr8);
  ASSERT_EQ(dec.decode(bytes(png), png.size(), bgr.view()), nullptr);
  for (int i = 0; i < w * h; ++i) {
    EXPECT_EQ(bgr.view().data[3 * i], rgba[static_cast<std::size_t>(4 * i + 2)]);
    EXPECT_EQ(bgr.view().data[3 * i + 2], rgba[static_cast<std::size_t>(4 * i)]);
  }
  const auto disp = gradient(w, h, 1, 65536);
  const std::string png16 = test::png_bytes(w, h, 16, 0, disp);
  ImageBuffer d(w, h, PixelFormat::kDisparity16);
  ASSERT_EQ(dec.decode(bytes(png16), png16.size(), d.view()), nullptr);
  for (int i = 0; i < w * h; ++i) {
    std::uint16_t v;
    std::memcpy(&v, d.view().data + 2 * i, 2);
    ASSERT_EQ(v, disp[static_cast<std::size_t>(i)]);
  }
}

TEST(ReplayPngDecoder, DamagedFilesAreRefusedWithAReason) {
  const int w = 16, h = 8;
  const std::string png = test::png_bytes(w, h, 8, 0, gradient(w, h, 1, 256));
  PngDecoder dec;
  ASSERT_TRUE(dec.init(static_cast<std::size_t>(h) * (w + 1)));
  ImageBuffer img(w, h, PixelFormat::kMono8);
  std::string bad_crc = png;
  bad_crc[bad_crc.size() - 20] ^= 0x5a;  // inside the IDAT chunk
  EXPECT_NE(dec.decode(bytes(bad_crc), bad_crc.size(), img.view()), nullptr);
  const std::string truncated = png.substr(0, png.size() - 30);
  EXPECT_STREQ(dec.decode(bytes(truncated), truncated.size(), img.view()), "truncated PNG chunk");
  ImageBuffer wrong(w + 1, h, PixelFormat::kMono8);
  EXPECT_STREQ(dec.decode(bytes(png), png.size(), wrong.view()), "PNG size differs from the first file's");
  ImageBuffer colour(w, h, PixelFormat::kBgr8);
  EXPECT_STREQ(dec.decode(bytes(png), png.size(), colour.view()), "gray PNG where a colour image is expected");
  // ... and the decoder still works afterwards.
  EXPECT_EQ(dec.decode(bytes(png), png.size(), img.view()), nullptr);
  PngHeader hdr;
  const std::string palette = test::png_bytes(w, h, 8, 3, gradient(w, h, 1, 256));
  EXPECT_STREQ(read_png_header(bytes(palette), palette.size(), &hdr),
               "unsupported PNG format (need 8-bit gray/RGB/RGBA/gray+alpha or 16-bit gray)");
}

TEST(ReplayPngDecoder, DecodeDoesNotAllocate) {
  ASSERT_TRUE(alloc_guard::active());
  const int w = 64, h = 48;
  const std::string png = test::png_bytes(w, h, 8, 2, gradient(w, h, 3, 256));
  PngDecoder dec;
  ASSERT_TRUE(dec.init(static_cast<std::size_t>(h) * (3 * w + 1)));
  ImageBuffer img(w, h, PixelFormat::kBgr8);
  alloc_guard::Scope scope;
  for (int i = 0; i < 5; ++i) ASSERT_EQ(dec.decode(bytes(png), png.size(), img.view()), nullptr);
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::hal::replay
