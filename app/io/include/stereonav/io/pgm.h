// Netpbm PGM (portable graymap) images: reading P5 (binary) and P2 (plain) with maxval 1..65535,
// writing P5 with maxval 255. Used for ROS map_server map images.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace stereonav::io {

class PgmError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Refusal limit per side (pixels): far above any map we serve, low enough that a corrupt header
// cannot make the reader ask for gigabytes.
inline constexpr int kPgmMaxSide = 20000;

struct PgmImage {
  int width = 0;
  int height = 0;
  int maxval = 255;                    // the white level; samples are 0..maxval
  std::vector<std::uint16_t> pixels;  // width * height samples, row 0 at the top, left to right
  std::uint16_t at(int x, int y) const {
    return pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)];
  }
};

// Reads a P5 or P2 file. Comments ('#' to the end of the line) may appear anywhere in the header.
// Bytes after the raster are ignored (Netpbm allows several images in one file). Throws PgmError
// naming the file and the problem: bad magic or header, maxval out of range, a side above
// kPgmMaxSide, truncated pixel data, a sample above maxval.
PgmImage read_pgm(const std::string& path);

// The same from bytes in memory; `name` starts every error message.
PgmImage parse_pgm(const std::uint8_t* data, std::size_t size, const std::string& name = "PGM");

// The bytes of a P5 file with maxval 255 holding `gray` (width * height bytes, row 0 at the top).
// `comment`, when not empty, is written as one '#' line after the magic (it must not hold a newline).
std::string format_pgm(int width, int height, const std::uint8_t* gray, const std::string& comment = "");

// Writes format_pgm's bytes to `path`; throws PgmError when the file cannot be written.
void write_pgm(const std::string& path, int width, int height, const std::uint8_t* gray,
               const std::string& comment = "");

}  // namespace stereonav::io
