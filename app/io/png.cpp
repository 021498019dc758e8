// PNG reader and writer for 8-bit gray / gray+alpha / RGB / RGBA, non-interlaced, after the PNG
// specification (RFC 2083, W3C PNG 2nd edition); zlib does the deflate part. Notes in
// docs/formats-map.md.
#include "stereonav/io/png.h"

#include <zlib.h>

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
constexpr std::uint32_t kMaxChunkLength = 0x7FFFFFFFu;  // the spec's limit, 2^31 - 1
// Deflate cannot expand data by more than about 1032:1; a file whose compressed data is shorter
// than raw / 1032 is truncated, and is refused before the raw buffer is allocated.
constexpr std::uint64_t kDeflateMaxRatio = 1032;
constexpr std::size_t kWriteIdatBytes = 1u << 20;  // split written data into IDAT chunks of 1 MiB

std::uint32_t be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}

std::string chunk_name(const std::uint8_t* p) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>(p[i]);
    s += ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z')) ? c : '?';
  }
  return s;
}

int channels_of(int color_type) {
  switch (color_type) {
    case 0: return 1;
    case 2: return 3;
    case 4: return 2;
    case 6: return 4;
    default: return 0;
  }
}

int paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

struct Span {
  const std::uint8_t* data;
  std::uint32_t size;
};

class PngParser {
 public:
  PngParser(const std::string& name, const std::uint8_t* data, std::size_t size)
      : name_(name), data_(data), size_(size) {}
  PngImage run();

 private:
  [[noreturn]] void fail(const std::string& what) const { throw PngError(name_ + ": " + what); }
  void read_ihdr(const std::uint8_t* d, std::uint32_t len);
  void inflate_all(std::vector<std::uint8_t>* raw, std::size_t raw_size);
  void unfilter(const std::vector<std::uint8_t>& raw, PngImage* img) const;

  std::string name_;
  const std::uint8_t* data_;
  std::size_t size_;
  int width_ = 0, height_ = 0, channels_ = 0;
  std::vector<Span> idat_;
  std::uint64_t idat_bytes_ = 0;
};

void PngParser::read_ihdr(const std::uint8_t* d, std::uint32_t len) {
  if (len != 13) fail("IHDR chunk is " + std::to_string(len) + " bytes (13 expected)");
  const std::uint32_t w = be32(d), h = be32(d + 4);
  const int depth = d[8], color = d[9], compression = d[10], filter = d[11], interlace = d[12];
  if (w == 0 || h == 0 || w > kMaxChunkLength || h > kMaxChunkLength) {
    fail("bad IHDR: image is " + std::to_string(w) + " x " + std::to_string(h));
  }
  const bool valid_combo = (color == 0 && (depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16)) ||
                           (color == 3 && (depth == 1 || depth == 2 || depth == 4 || depth == 8)) ||
                           ((color == 2 || color == 4 || color == 6) && (depth == 8 || depth == 16));
  if (!valid_combo) {
    fail("bad IHDR: bit depth " + std::to_string(depth) + " with colour type " + std::to_string(color) +
         " is not a valid PNG combination");
  }
  if (compression != 0) fail("bad IHDR: unknown compression method " + std::to_string(compression));
  if (filter != 0) fail("bad IHDR: unknown filter method " + std::to_string(filter));
  if (interlace > 1) fail("bad IHDR: unknown interlace method " + std::to_string(interlace));
  if (color == 3) fail("unsupported PNG: palette images (colour type 3); save as gray or RGB");
  if (depth != 8) {
    fail("unsupported PNG: " + std::to_string(depth) + "-bit samples (only 8-bit gray, gray+alpha, RGB, RGBA)");
  }
  if (interlace == 1) fail("unsupported PNG: interlaced (Adam7); save without interlacing");
  if (w > static_cast<std::uint32_t>(kPngMaxSide) || h > static_cast<std::uint32_t>(kPngMaxSide)) {
    fail("image is " + std::to_string(w) + " x " + std::to_string(h) + ", above the reader's limit of " +
         std::to_string(kPngMaxSide) + " per side");
  }
  width_ = static_cast<int>(w);
  height_ = static_cast<int>(h);
  channels_ = channels_of(color);
}

PngImage PngParser::run() {
  if (data_ == nullptr && size_ != 0) fail("null data");
  if (size_ < 8 || std::memcmp(data_, kSignature, 8) != 0) fail("not a PNG file (bad signature)");
  std::size_t pos = 8;
  bool have_ihdr = false, have_iend = false, idat_done = false;
  std::string last;
  while (pos < size_) {
    if (size_ - pos < 12) fail("truncated: incomplete chunk header at byte " + std::to_string(pos));
    const std::uint32_t len = be32(data_ + pos);
    const std::uint8_t* type = data_ + pos + 4;
    const std::string name = chunk_name(type);
    if (len > kMaxChunkLength) fail("chunk '" + name + "' length " + std::to_string(len) + " exceeds 2^31-1");
    if (size_ - pos - 12 < len) {
      fail("truncated: chunk '" + name + "' needs " + std::to_string(len) + " bytes, " +
           std::to_string(size_ - pos - 12) + " remain");
    }
    for (int i = 0; i < 4; ++i) {
      const char c = static_cast<char>(type[i]);
      if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'))) fail("bad chunk type at byte " + std::to_string(pos));
    }
    const std::uint8_t* d = type + 4;
    const std::uint32_t stored_crc = be32(d + len);
    const std::uint32_t crc = static_cast<std::uint32_t>(::crc32(0L, type, 4 + len));
    if (crc != stored_crc) fail("bad CRC in chunk '" + name + "' (the file is corrupt)");
    pos += 12 + static_cast<std::size_t>(len);

    if (!have_ihdr && name != "IHDR") fail("first chunk is '" + name + "', not IHDR");
    if (name == "IHDR") {
      if (have_ihdr) fail("second IHDR chunk");
      read_ihdr(d, len);
      have_ihdr = true;
    } else if (name == "IDAT") {
      if (idat_done) fail("IDAT chunks are not consecutive");
      idat_.push_back(Span{d, len});
      idat_bytes_ += len;
    } else if (name == "IEND") {
      have_iend = true;
      break;  // anything after IEND is not part of the image
    } else if (name == "PLTE") {
      if (channels_ == 1 || channels_ == 2) fail("PLTE chunk in a grayscale image");
      // A suggested palette for a truecolour image: not needed to decode it.
    } else if (type[0] >= 'A' && type[0] <= 'Z') {
      fail("unknown critical chunk '" + name + "'");
    }
    if (!idat_.empty() && name != "IDAT") idat_done = true;
  }
  if (!have_ihdr) fail("truncated: no IHDR chunk");
  if (idat_.empty()) fail("no image data (IDAT chunk)");
  if (!have_iend) fail("truncated: no IEND chunk");

  const std::size_t stride = 1 + static_cast<std::size_t>(width_) * static_cast<std::size_t>(channels_);
  const std::size_t raw_size = stride * static_cast<std::size_t>(height_);
  if (idat_bytes_ * kDeflateMaxRatio + 1024 < raw_size) {
    fail("truncated: " + std::to_string(idat_bytes_) + " bytes of compressed data cannot hold the " +
         std::to_string(raw_size) + " bytes a " + std::to_string(width_) + " x " + std::to_string(height_) +
         " image needs");
  }
  std::vector<std::uint8_t> raw;
  inflate_all(&raw, raw_size);
  PngImage img;
  unfilter(raw, &img);
  return img;
}

void PngParser::inflate_all(std::vector<std::uint8_t>* raw, std::size_t raw_size) {
  // One spare byte: data that decompresses past the image's size fills it and is reported.
  raw->resize(raw_size + 1);
  z_stream zs;
  std::memset(&zs, 0, sizeof(zs));
  if (inflateInit(&zs) != Z_OK) fail("zlib inflateInit failed");
  zs.next_out = raw->data();
  zs.avail_out = static_cast<uInt>(raw->size());
  int ret = Z_OK;
  for (const Span& s : idat_) {
    zs.next_in = const_cast<Bytef*>(s.data);  // zlib's API is not const-correct; it does not write input
    zs.avail_in = s.size;
    while (zs.avail_in > 0 && zs.avail_out > 0) {
      ret = inflate(&zs, Z_NO_FLUSH);
      if (ret != Z_OK) break;
    }
    if (ret != Z_OK || zs.avail_out == 0) break;
  }
  const uLong produced = zs.total_out;
  const std::string msg = zs.msg != nullptr ? zs.msg : "";
  inflateEnd(&zs);
  if (ret == Z_DATA_ERROR || ret == Z_NEED_DICT || ret == Z_MEM_ERROR || ret == Z_STREAM_ERROR) {
    fail("corrupt compressed image data (zlib: " + (msg.empty() ? std::to_string(ret) : msg) + ")");
  }
  if (produced > raw_size) {
    fail("compressed image data holds more than the " + std::to_string(raw_size) + " bytes the header implies");
  }
  if (ret != Z_STREAM_END) {
    fail("truncated: compressed image data ends after " + std::to_string(produced) + " of " +
         std::to_string(raw_size) + " bytes");
  }
  if (produced < raw_size) {
    fail("image data too short: " + std::to_string(produced) + " bytes, the header implies " +
         std::to_string(raw_size));
  }
  raw->resize(raw_size);
}

void PngParser::unfilter(const std::vector<std::uint8_t>& raw, PngImage* img) const {
  const std::size_t row_bytes = static_cast<std::size_t>(width_) * static_cast<std::size_t>(channels_);
  const std::size_t bpp = static_cast<std::size_t>(channels_);  // bytes per pixel at 8 bits per sample
  img->width = width_;
  img->height = height_;
  img->channels = channels_;
  img->pixels.resize(row_bytes * static_cast<std::size_t>(height_));
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* in = raw.data() + static_cast<std::size_t>(y) * (row_bytes + 1);
    const int filter = in[0];
    ++in;
    std::uint8_t* out = img->pixels.data() + static_cast<std::size_t>(y) * row_bytes;
    const std::uint8_t* up = y > 0 ? out - row_bytes : nullptr;  // the row above, already decoded
    for (std::size_t i = 0; i < row_bytes; ++i) {
      const int a = i >= bpp ? out[i - bpp] : 0;
      const int b = up != nullptr ? up[i] : 0;
      const int c = (up != nullptr && i >= bpp) ? up[i - bpp] : 0;
      int pred = 0;
      switch (filter) {
        case 0: pred = 0; break;
        case 1: pred = a; break;
        case 2: pred = b; break;
        case 3: pred = (a + b) / 2; break;
        case 4: pred = paeth(a, b, c); break;
        default: fail("bad filter type " + std::to_string(filter) + " on row " + std::to_string(y));
      }
      out[i] = static_cast<std::uint8_t>(in[i] + pred);
    }
  }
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
  return PngParser(name, data, size).run();
}

PngImage read_png(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw PngError(path + ": is a directory, not an image");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PngError(path + ": cannot open: " + std::strerror(errno));
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw PngError(path + ": read error");
  return parse_png(bytes.data(), bytes.size(), path);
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
