// PNG reading through libpng (every colour type, bit depth, palette, transparency and interlacing)
// and our writer for 8-bit gray / gray+alpha / RGB / RGBA and 16-bit gray, after the PNG
// specification (W3C PNG 2nd edition); zlib does the deflate part. Notes in docs/formats-map.md.
#include "stereonav/io/png.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace stereonav::io {

namespace {

constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
constexpr std::size_t kWriteIdatBytes = 1u << 20;  // split written data into IDAT chunks of 1 MiB
// Deflate cannot expand data by more than about 1032:1: a file claiming more pixels than its size
// can hold is refused before the pixel buffer is allocated.
constexpr std::uint64_t kDeflateMaxRatio = 1032;

int paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

void put_be32(std::string& s, std::uint32_t v) {
  s += static_cast<char>(v >> 24);
  s += static_cast<char>(v >> 16);
  s += static_cast<char>(v >> 8);
  s += static_cast<char>(v);
}

void put_chunk(std::string& s, const char* type, const std::uint8_t* data, std::size_t len) {
  put_be32(s, static_cast<std::uint32_t>(len));
  const std::size_t start = s.size();
  s.append(type, 4);
  if (len > 0) s.append(reinterpret_cast<const char*>(data), len);
  const uLong crc = ::crc32(0L, reinterpret_cast<const Bytef*>(s.data() + start), static_cast<uInt>(4 + len));
  put_be32(s, static_cast<std::uint32_t>(crc));
}

}  // namespace

PngImage parse_png(const std::uint8_t* data, std::size_t size, const std::string& name) {
  if (size < 8 || std::memcmp(data, kSignature, 8) != 0) throw PngError(name + ": not a PNG file (bad signature)");
  // libpng's simplified API: every colour type and bit depth, palettes (tRNS as alpha), Adam7
  // interlacing; errors come back in image.message, never as a longjmp through our frames.
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&image, data, size) == 0) {
    throw PngError(name + ": " + image.message);
  }
  struct Free {
    png_image* i;
    ~Free() { png_image_free(i); }
  } free_on_exit{&image};
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);
  if (image.width > static_cast<png_uint_32>(kPngMaxSide) || image.height > static_cast<png_uint_32>(kPngMaxSide)) {
    throw PngError(name + ": image is " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                   ", above the reader's limit of " + std::to_string(kPngMaxSide) + " per side");
  }
  const bool color = (image.format & PNG_FORMAT_FLAG_COLOR) != 0, alpha = (image.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  const bool wide = (image.format & PNG_FORMAT_FLAG_LINEAR) != 0;  // 16-bit samples in the file
  const int channels = (color ? 3 : 1) + (alpha ? 1 : 0);
  const std::uint64_t samples = static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) * static_cast<std::uint64_t>(channels);
  // The raw (filtered) image data the IHDR implies, from its bit depth and colour type (libpng
  // validated both); a file shorter than that over deflate's best ratio cannot hold it.
  const int file_samples[7] = {1, 0, 3, 1, 2, 0, 4};  // per pixel, by colour type (3: palette index)
  // (libpng read the IHDR, so the file holds at least the signature and that 25-byte chunk.)
  const std::uint64_t bits_per_px = static_cast<std::uint64_t>(data[24]) * static_cast<std::uint64_t>(file_samples[data[25] % 7]);
  const std::uint64_t raw = static_cast<std::uint64_t>(h) * (1 + (static_cast<std::uint64_t>(w) * bits_per_px + 7) / 8);
  if (raw > static_cast<std::uint64_t>(size) * kDeflateMaxRatio) {
    throw PngError(name + ": " + std::to_string(size) + " bytes cannot hold a " + std::to_string(w) + " x " +
                   std::to_string(h) + " image (truncated or corrupt)");
  }
  PngImage img;
  img.width = w;
  img.height = h;
  img.channels = channels;
  img.pixels.resize(static_cast<std::size_t>(samples));
  if (!wide) {
    // 8-bit output of 8-bit (or lower, or palette) data: the samples as stored.
    image.format = (color ? PNG_FORMAT_FLAG_COLOR : 0u) | (alpha ? PNG_FORMAT_FLAG_ALPHA : 0u);
    if (png_image_finish_read(&image, nullptr, img.pixels.data(), 0, nullptr) == 0) throw PngError(name + ": " + image.message);
    return img;
  }
  // 16-bit data: read as is (the linear formats keep a 16-bit file's values), then to 8 bits by
  // rounding v * 255 / 65535. libpng premultiplies linear colour by alpha: undone first.
  std::vector<std::uint16_t> wide_px(static_cast<std::size_t>(samples));
  image.format = PNG_FORMAT_FLAG_LINEAR | (color ? PNG_FORMAT_FLAG_COLOR : 0u) | (alpha ? PNG_FORMAT_FLAG_ALPHA : 0u);
  if (png_image_finish_read(&image, nullptr, wide_px.data(), 0, nullptr) == 0) throw PngError(name + ": " + image.message);
  const std::size_t px_count = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  for (std::size_t i = 0; i < px_count; ++i) {
    std::uint16_t* p = wide_px.data() + i * static_cast<std::size_t>(channels);
    const int colour_channels = channels - (alpha ? 1 : 0);
    if (alpha) {
      const std::uint32_t a = p[channels - 1];
      for (int c = 0; c < colour_channels; ++c) {
        p[c] = a == 0 ? 0 : static_cast<std::uint16_t>(std::min<std::uint32_t>(65535u, (p[c] * 65535u + a / 2) / a));
      }
    }
    for (int c = 0; c < channels; ++c) {
      img.pixels[i * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)] =
          static_cast<std::uint8_t>((static_cast<std::uint32_t>(p[c]) * 255u + 32767u) / 65535u);
    }
  }
  return img;
}

namespace {

std::vector<std::uint8_t> read_file_bytes(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw PngError(path + ": is a directory, not an image");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PngError(path + ": cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw PngError(path + ": read error");
  return bytes;
}

}  // namespace

PngImage read_png(const std::string& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  return parse_png(bytes.data(), bytes.size(), path);
}

GrayImage16 parse_png_gray16(const std::uint8_t* data, std::size_t size, const std::string& name) {
  if (size < 8 || std::memcmp(data, kSignature, 8) != 0) throw PngError(name + ": not a PNG file (bad signature)");
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&image, data, size) == 0) throw PngError(name + ": " + image.message);
  struct Free {
    png_image* i;
    ~Free() { png_image_free(i); }
  } free_on_exit{&image};
  // The IHDR's own depth and colour type (bytes 24, 25; libpng read it): a palette or colour file
  // is refused, not converted.
  const int depth = data[24], colour = data[25];
  if (colour != 0 || (depth != 8 && depth != 16)) {
    throw PngError(name + ": a disparity image must be 8- or 16-bit gray without alpha; this file has colour type " +
                   std::to_string(colour) + " at " + std::to_string(depth) + " bits");
  }
  if (image.width > static_cast<png_uint_32>(kPngMaxSide) || image.height > static_cast<png_uint_32>(kPngMaxSide)) {
    throw PngError(name + ": image is " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                   ", above the reader's limit of " + std::to_string(kPngMaxSide) + " per side");
  }
  const std::uint64_t raw = static_cast<std::uint64_t>(image.height) *
                            (1 + (static_cast<std::uint64_t>(image.width) * static_cast<std::uint64_t>(depth) + 7) / 8);
  if (raw > static_cast<std::uint64_t>(size) * kDeflateMaxRatio) {
    throw PngError(name + ": " + std::to_string(size) + " bytes cannot hold a " + std::to_string(image.width) + " x " +
                   std::to_string(image.height) + " image (truncated or corrupt)");
  }
  GrayImage16 img;
  img.width = static_cast<int>(image.width);
  img.height = static_cast<int>(image.height);
  img.bit_depth = depth;
  const std::size_t n = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  img.pixels.resize(n);
  if (depth == 16) {
    // The linear 16-bit format keeps a gAMA-less 16-bit file's values as stored.
    image.format = PNG_FORMAT_LINEAR_Y;
    if (png_image_finish_read(&image, nullptr, img.pixels.data(), 0, nullptr) == 0) throw PngError(name + ": " + image.message);
  } else {
    std::vector<std::uint8_t> narrow(n);
    image.format = PNG_FORMAT_GRAY;
    if (png_image_finish_read(&image, nullptr, narrow.data(), 0, nullptr) == 0) throw PngError(name + ": " + image.message);
    for (std::size_t i = 0; i < n; ++i) img.pixels[i] = narrow[i];
  }
  return img;
}

GrayImage16 read_png_gray16(const std::string& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  return parse_png_gray16(bytes.data(), bytes.size(), path);
}

namespace {

// `pixels`: rows of width * channels samples of `depth` bits (8, or 16 big-endian), row 0 at the top.
std::string encode_png(int width, int height, int channels, int depth, const std::uint8_t* pixels) {
  if (width <= 0 || height <= 0) {
    throw PngError("format_png: image is " + std::to_string(width) + " x " + std::to_string(height));
  }
  if (channels < 1 || channels > 4) throw PngError("format_png: channels must be 1..4, not " + std::to_string(channels));
  if (pixels == nullptr) throw PngError("format_png: null pixels");
  const std::size_t bpp = static_cast<std::size_t>(channels) * static_cast<std::size_t>(depth / 8);
  const std::size_t row_bytes = static_cast<std::size_t>(width) * bpp;
  if (row_bytes + 1 > static_cast<std::size_t>(UINT_MAX) / static_cast<std::size_t>(height)) {
    throw PngError("format_png: image too large");
  }

  // Filtering: for each row try the five filters and keep the one whose output, read as signed
  // bytes, has the smallest sum of magnitudes (the PNG specification's suggested heuristic).
  std::vector<std::uint8_t> filtered((row_bytes + 1) * static_cast<std::size_t>(height));
  std::vector<std::uint8_t> trial[5];
  for (auto& t : trial) t.resize(row_bytes);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* cur = pixels + static_cast<std::size_t>(y) * row_bytes;
    const std::uint8_t* up = y > 0 ? cur - row_bytes : nullptr;
    for (std::size_t i = 0; i < row_bytes; ++i) {
      const int x = cur[i];
      const int a = i >= bpp ? cur[i - bpp] : 0;
      const int b = up != nullptr ? up[i] : 0;
      const int c = (up != nullptr && i >= bpp) ? up[i - bpp] : 0;
      trial[0][i] = static_cast<std::uint8_t>(x);
      trial[1][i] = static_cast<std::uint8_t>(x - a);
      trial[2][i] = static_cast<std::uint8_t>(x - b);
      trial[3][i] = static_cast<std::uint8_t>(x - (a + b) / 2);
      trial[4][i] = static_cast<std::uint8_t>(x - paeth(a, b, c));
    }
    int best = 0;
    std::uint64_t best_cost = UINT64_MAX;
    for (int f = 0; f < 5; ++f) {
      std::uint64_t cost = 0;
      for (std::size_t i = 0; i < row_bytes; ++i) cost += static_cast<std::uint64_t>(std::abs(static_cast<std::int8_t>(trial[f][i])));
      if (cost < best_cost) {
        best_cost = cost;
        best = f;
      }
    }
    std::uint8_t* out = filtered.data() + static_cast<std::size_t>(y) * (row_bytes + 1);
    out[0] = static_cast<std::uint8_t>(best);
    std::memcpy(out + 1, trial[best].data(), row_bytes);
  }

  uLongf comp_size = compressBound(static_cast<uLong>(filtered.size()));
  std::vector<std::uint8_t> comp(comp_size);
  if (compress2(comp.data(), &comp_size, filtered.data(), static_cast<uLong>(filtered.size()), Z_DEFAULT_COMPRESSION) !=
      Z_OK) {
    throw PngError("format_png: zlib compression failed");
  }

  std::string s(reinterpret_cast<const char*>(kSignature), 8);
  const std::uint32_t w = static_cast<std::uint32_t>(width), h = static_cast<std::uint32_t>(height);
  const std::uint8_t color_type = channels == 1 ? 0 : channels == 2 ? 4 : channels == 3 ? 2 : 6;
  // width, height (big-endian), bit depth, colour type, compression 0, filter 0, no interlace
  const std::uint8_t ihdr[13] = {static_cast<std::uint8_t>(w >> 24), static_cast<std::uint8_t>(w >> 16),
                                 static_cast<std::uint8_t>(w >> 8),  static_cast<std::uint8_t>(w),
                                 static_cast<std::uint8_t>(h >> 24), static_cast<std::uint8_t>(h >> 16),
                                 static_cast<std::uint8_t>(h >> 8),  static_cast<std::uint8_t>(h),
                                 static_cast<std::uint8_t>(depth), color_type, 0, 0, 0};
  put_chunk(s, "IHDR", ihdr, sizeof(ihdr));
  for (std::size_t off = 0; off < comp_size; off += kWriteIdatBytes) {
    const std::size_t n = comp_size - off < kWriteIdatBytes ? comp_size - off : kWriteIdatBytes;
    put_chunk(s, "IDAT", comp.data() + off, n);
  }
  put_chunk(s, "IEND", nullptr, 0);
  return s;
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw PngError(path + ": cannot create: " + std::strerror(errno));
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw PngError(path + ": write error");
}

}  // namespace

std::string format_png(int width, int height, int channels, const std::uint8_t* pixels) {
  return encode_png(width, height, channels, 8, pixels);
}

std::string format_png16(int width, int height, const std::uint16_t* gray) {
  if (gray == nullptr) throw PngError("format_png16: null pixels");
  if (width <= 0 || height <= 0) throw PngError("format_png16: image is " + std::to_string(width) + " x " + std::to_string(height));
  std::vector<std::uint8_t> be(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 2);
  for (std::size_t i = 0; i < be.size() / 2; ++i) {  // PNG samples are big-endian
    be[2 * i] = static_cast<std::uint8_t>(gray[i] >> 8);
    be[2 * i + 1] = static_cast<std::uint8_t>(gray[i] & 0xff);
  }
  return encode_png(width, height, 1, 16, be.data());
}

void write_png16(const std::string& path, int width, int height, const std::uint16_t* gray) {
  write_bytes(path, format_png16(width, height, gray));
}

void write_png(const std::string& path, int width, int height, int channels, const std::uint8_t* pixels) {
  write_bytes(path, format_png(width, height, channels, pixels));
}

}  // namespace stereonav::io
