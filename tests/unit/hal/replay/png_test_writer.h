// Writes small PNG files for the replay tests, cycling through all five row filter types so the
// decoder's unfiltering is exercised. Test-only: allocates freely.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace stereonav::test {

inline void put_be32(std::string& s, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) s.push_back(static_cast<char>((v >> shift) & 0xff));
}

inline void put_chunk(std::string& png, const char* type, const std::string& body) {
  put_be32(png, static_cast<std::uint32_t>(body.size()));
  const std::string typed = std::string(type, 4) + body;
  png += typed;
  put_be32(png, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(typed.data()),
                                                 static_cast<uInt>(typed.size()))));
}

inline int paeth_predictor(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}

// `samples`: width * height * channels samples (bytes for depth 8, values for depth 16).
inline std::string png_bytes(int width, int height, int depth, int color_type, const std::vector<int>& samples,
                             std::size_t idat_split = 0) {
  const int channels = color_type == 2 ? 3 : color_type == 4 ? 2 : color_type == 6 ? 4 : 1;
  const std::size_t bpp = static_cast<std::size_t>(channels * depth / 8);
  const std::size_t rb = static_cast<std::size_t>(width) * bpp;
  std::vector<std::uint8_t> rows(static_cast<std::size_t>(height) * rb);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (depth == 8) {
      rows[i] = static_cast<std::uint8_t>(samples[i]);
    } else {
      rows[2 * i] = static_cast<std::uint8_t>(samples[i] >> 8);
      rows[2 * i + 1] = static_cast<std::uint8_t>(samples[i] & 0xff);
    }
  }
  std::string raw;
  for (int y = 0; y < height; ++y) {
    const int filter = y % 5;
    raw.push_back(static_cast<char>(filter));
    const std::uint8_t* cur = rows.data() + static_cast<std::size_t>(y) * rb;
    const std::uint8_t* prev = y > 0 ? cur - rb : nullptr;
    for (std::size_t i = 0; i < rb; ++i) {
      const int a = i >= bpp ? cur[i - bpp] : 0, b = prev ? prev[i] : 0, c = (prev && i >= bpp) ? prev[i - bpp] : 0;
      const int pred = filter == 0 ? 0 : filter == 1 ? a : filter == 2 ? b : filter == 3 ? (a + b) / 2 : paeth_predictor(a, b, c);
      raw.push_back(static_cast<char>((cur[i] - pred) & 0xff));
    }
  }
  uLongf zlen = compressBound(static_cast<uLong>(raw.size()));
  std::string z(zlen, '\0');
  compress2(reinterpret_cast<Bytef*>(&z[0]), &zlen, reinterpret_cast<const Bytef*>(raw.data()),
            static_cast<uLong>(raw.size()), 6);
  z.resize(zlen);
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(width));
  put_be32(ihdr, static_cast<std::uint32_t>(height));
  ihdr += std::string{static_cast<char>(depth), static_cast<char>(color_type), 0, 0, 0};
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "tEXt", std::string("Comment\0test", 12));  // an ancillary chunk to skip
  if (idat_split > 0 && idat_split < z.size()) {  // image data across two IDAT chunks
    put_chunk(png, "IDAT", z.substr(0, idat_split));
    put_chunk(png, "IDAT", z.substr(idat_split));
  } else {
    put_chunk(png, "IDAT", z);
  }
  put_chunk(png, "IEND", "");
  return png;
}

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

}  // namespace stereonav::test
