// A minimal PNG decoder for replay files (RFC 2083 / W3C PNG 2nd edition): non-interlaced gray,
// gray+alpha, RGB and RGBA at 8 bits, gray at 16 bits. All memory is allocated by init(); decode()
// never allocates (zlib draws its state and window from a fixed arena), so it can run per grab.
// hal/ cannot use app/io's PNG reader (it allocates per image and lives above hal).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <zlib.h>

#include "stereonav/hal/camera.h"

namespace stereonav::hal::replay {

struct PngHeader {
  int width = 0;
  int height = 0;
  int bit_depth = 0;   // 8 or 16
  int color_type = 0;  // 0 gray, 2 RGB, 4 gray+alpha, 6 RGBA
  int channels() const { return color_type == 2 ? 3 : color_type == 4 ? 2 : color_type == 6 ? 4 : 1; }
  std::size_t row_bytes() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(channels()) * static_cast<std::size_t>(bit_depth / 8);
  }
};

// Bytes read_png_header needs: signature + IHDR chunk.
inline constexpr std::size_t kPngHeaderBytes = 33;

// Parses the signature and IHDR. nullptr on success, else a static message naming the problem
// (unsupported depth, colour type or interlacing included).
const char* read_png_header(const std::uint8_t* data, std::size_t size, PngHeader* header);

class PngDecoder {
 public:
  PngDecoder();
  ~PngDecoder();
  PngDecoder(const PngDecoder&) = delete;
  PngDecoder& operator=(const PngDecoder&) = delete;

  // Scratch for images of at most `max_raw_bytes` of unfiltered data (height * (1 + row bytes)).
  bool init(std::size_t max_raw_bytes);

  // Decodes a whole PNG file in memory into `out`, converting: gray/gray+alpha -> kMono8,
  // RGB/RGBA -> kBgr8 (swapped, alpha dropped), gray16 -> kDisparity16 (host byte order). The
  // size must match `out` and the conversion must exist. nullptr on success, else a static
  // message (CRC, truncation, corrupt deflate data, bad filter type, size mismatch).
  const char* decode(const std::uint8_t* data, std::size_t size, const ImageView& out);

 private:
  static void* arena_alloc(void* self, unsigned items, unsigned size);
  static void arena_free(void* self, void* p);
  const char* convert_rows(const PngHeader& h, const ImageView& out);

  std::unique_ptr<std::uint8_t[]> raw_;
  std::size_t raw_capacity_ = 0;
  // zlib's inflate state + 32 KiB window, allocated once from here.
  std::unique_ptr<std::uint8_t[]> arena_;
  std::size_t arena_used_ = 0;
  z_stream zs_{};
  bool zs_ready_ = false;
};

}  // namespace stereonav::hal::replay
