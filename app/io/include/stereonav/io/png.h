// PNG images (RFC 2083 / W3C PNG): read through libpng (every colour type, bit depth, palette,
// interlacing, transparency) to 8 bits per sample, or gray samples as stored (disparity images);
// written by our encoder (8-bit gray, gray+alpha, RGB, RGBA; 16-bit gray). Used for map images
// (map_server accepts PNG), pictures of maps and plans, and 16-bit disparity images.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace stereonav::io {

class PngError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Refusal limit per side (pixels) when reading: far above any map or picture we handle, low
// enough that a corrupt header cannot make the reader ask for gigabytes.
inline constexpr int kPngMaxSide = 20000;

struct PngImage {
  int width = 0;
  int height = 0;
  int channels = 0;                   // 1 gray, 2 gray+alpha, 3 RGB, 4 RGBA
  std::vector<std::uint8_t> pixels;  // width * height * channels, row 0 at the top, channels interleaved
  std::uint8_t at(int x, int y, int c) const {
    return pixels[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) *
                      static_cast<std::size_t>(channels) +
                  static_cast<std::size_t>(c)];
  }
};

// Reads a PNG file of any colour type and bit depth (palette and tRNS become RGB(A); 16-bit samples
// are rounded to 8 bits). Throws PngError naming the file and the problem: bad signature or CRC,
// a side above kPngMaxSide, corrupt or truncated compressed data.
PngImage read_png(const std::string& path);

// The same from bytes in memory; `name` starts every error message.
PngImage parse_png(const std::uint8_t* data, std::size_t size, const std::string& name = "PNG");

// The bytes of a PNG holding `pixels` (width * height * channels, row 0 at the top; channels 1..4
// as in PngImage), 8 bits per sample, per-row filter chosen by the minimum-sum-of-absolute-
// differences heuristic. Throws PngError on bad arguments.
std::string format_png(int width, int height, int channels, const std::uint8_t* pixels);

// Writes format_png's bytes to `path`; throws PngError when the file cannot be written.
void write_png(const std::string& path, int width, int height, int channels, const std::uint8_t* pixels);

// A 16-bit gray PNG of `gray` (width * height samples, row 0 at the top; raw values, no gAMA chunk,
// as OpenCV's imwrite and KITTI's disparity maps): disparity images (`grab --save`, `replay:`).
std::string format_png16(int width, int height, const std::uint16_t* gray);

// A single-channel image with its samples as stored in the file (8- or 16-bit gray): disparity
// images (`stereonav process --disparity`), whose values are fixed-point pixels, not brightness.
struct GrayImage16 {
  int width = 0;
  int height = 0;
  int bit_depth = 0;                   // 8 or 16, as in the file
  std::vector<std::uint16_t> pixels;   // width * height, row 0 at the top
};
// Throws PngError naming the file for anything but 8- or 16-bit gray without alpha (a colour or
// palette image is not a disparity image), and as read_png otherwise.
GrayImage16 read_png_gray16(const std::string& path);
GrayImage16 parse_png_gray16(const std::uint8_t* data, std::size_t size, const std::string& name = "PNG");
void write_png16(const std::string& path, int width, int height, const std::uint16_t* gray);

}  // namespace stereonav::io
