// PNG decoding for replay (see png_decoder.h). Chunk layout, filter types and the Paeth predictor
// follow the W3C PNG specification, 2nd edition (sections 5, 9); zlib does the inflate.
#include "png_decoder.h"

#include <cstdlib>
#include <cstring>

namespace stereonav::hal::replay {
namespace {

constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
// inflate's state (about 7 KiB) and its 32 KiB window, with room to spare.
constexpr std::size_t kArenaBytes = 64 * 1024;

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

int paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

}  // namespace

const char* read_png_header(const std::uint8_t* data, std::size_t size, PngHeader* header) {
  if (size < kPngHeaderBytes || std::memcmp(data, kSignature, 8) != 0) return "not a PNG file (bad signature)";
  if (be32(data + 8) != 13 || std::memcmp(data + 12, "IHDR", 4) != 0) return "PNG without IHDR first";
  const std::uint8_t* ihdr = data + 16;
  const std::uint32_t w = be32(ihdr), h = be32(ihdr + 4);
  if (w == 0 || h == 0 || w > 20000 || h > 20000) return "PNG size out of range (1..20000 per side)";
  if (crc32(crc32(0L, Z_NULL, 0), data + 12, 17) != be32(data + 29)) return "PNG IHDR CRC mismatch";
  if (ihdr[10] != 0 || ihdr[11] != 0) return "PNG compression/filter method not 0";
  if (ihdr[12] != 0) return "interlaced PNG not supported";
  const int depth = ihdr[8], color = ihdr[9];
  const bool ok8 = depth == 8 && (color == 0 || color == 2 || color == 4 || color == 6);
  const bool ok16 = depth == 16 && color == 0;
  if (!ok8 && !ok16) return "unsupported PNG format (need 8-bit gray/RGB/RGBA/gray+alpha or 16-bit gray)";
  header->width = static_cast<int>(w);
  header->height = static_cast<int>(h);
  header->bit_depth = depth;
  header->color_type = color;
  return nullptr;
}

PngDecoder::PngDecoder() = default;

PngDecoder::~PngDecoder() {
  if (zs_ready_) inflateEnd(&zs_);
}

void* PngDecoder::arena_alloc(void* self, unsigned items, unsigned size) {
  auto* d = static_cast<PngDecoder*>(self);
  const std::size_t bytes = (static_cast<std::size_t>(items) * size + 15) & ~std::size_t{15};
  if (d->arena_used_ + bytes > kArenaBytes) return Z_NULL;
  void* p = d->arena_.get() + d->arena_used_;
  d->arena_used_ += bytes;
  return p;
}

void PngDecoder::arena_free(void*, void*) {}  // the arena lives as long as the decoder

bool PngDecoder::init(std::size_t max_raw_bytes) {
  raw_.reset(new std::uint8_t[max_raw_bytes]);
  raw_capacity_ = max_raw_bytes;
  if (!arena_) arena_.reset(new std::uint8_t[kArenaBytes]);
  if (zs_ready_) return true;
  zs_.zalloc = &PngDecoder::arena_alloc;
  zs_.zfree = &PngDecoder::arena_free;
  zs_.opaque = this;
  zs_ready_ = inflateInit(&zs_) == Z_OK;
  return zs_ready_;
}

const char* PngDecoder::decode(const std::uint8_t* data, std::size_t size, const ImageView& out) {
  PngHeader h;
  if (const char* e = read_png_header(data, size, &h)) return e;
  if (h.width != out.width || h.height != out.height) return "PNG size differs from the first file's";
  const std::size_t raw_bytes = static_cast<std::size_t>(h.height) * (1 + h.row_bytes());
  if (!zs_ready_ || raw_bytes > raw_capacity_) return "PNG larger than the decoder was sized for";
  if (inflateReset(&zs_) != Z_OK) return "zlib inflateReset failed";
  zs_.next_out = raw_.get();
  zs_.avail_out = static_cast<uInt>(raw_bytes);
  bool stream_end = false, iend = false;
  std::size_t pos = 8;
  while (!iend) {
    if (pos + 12 > size) return "truncated PNG";
    const std::uint32_t len = be32(data + pos);
    if (len > size - pos - 12) return "truncated PNG chunk";
    const std::uint8_t* type = data + pos + 4;
    const std::uint8_t* body = data + pos + 8;
    if (crc32(crc32(0L, Z_NULL, 0), type, len + 4) != be32(body + len)) return "PNG chunk CRC mismatch";
    if (std::memcmp(type, "IDAT", 4) == 0 && !stream_end) {
      zs_.next_in = const_cast<Bytef*>(body);  // zlib does not write its input
      zs_.avail_in = len;
      while (zs_.avail_in > 0) {
        const int ret = inflate(&zs_, Z_NO_FLUSH);
        if (ret == Z_STREAM_END) {
          stream_end = true;
          break;
        }
        if (ret != Z_OK) return "corrupt PNG image data (inflate failed)";
        if (zs_.avail_out == 0 && zs_.avail_in > 0) return "PNG image data longer than the image";
      }
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      iend = true;
    } else if ((type[0] & 0x20) == 0 && std::memcmp(type, "IHDR", 4) != 0) {
      return "unknown critical PNG chunk";  // PLTE included: palette images are not supported
    }
    pos += 12 + len;
  }
  if (!stream_end || zs_.avail_out != 0) return "PNG image data shorter than the image";
  return convert_rows(h, out);
}

const char* PngDecoder::convert_rows(const PngHeader& h, const ImageView& out) {
  const std::size_t rb = h.row_bytes();
  const std::size_t bpp = static_cast<std::size_t>(h.channels()) * static_cast<std::size_t>(h.bit_depth / 8);
  const int ch = h.channels();
  std::uint8_t* prev = nullptr;
  for (int y = 0; y < h.height; ++y) {
    std::uint8_t* row = raw_.get() + static_cast<std::size_t>(y) * (rb + 1);
    const std::uint8_t filter = row[0];
    std::uint8_t* px = row + 1;
    switch (filter) {
      case 0: break;
      case 1:
        for (std::size_t i = bpp; i < rb; ++i) px[i] = static_cast<std::uint8_t>(px[i] + px[i - bpp]);
        break;
      case 2:
        if (prev) for (std::size_t i = 0; i < rb; ++i) px[i] = static_cast<std::uint8_t>(px[i] + prev[i]);
        break;
      case 3:
        for (std::size_t i = 0; i < rb; ++i) {
          const int a = i >= bpp ? px[i - bpp] : 0, b = prev ? prev[i] : 0;
          px[i] = static_cast<std::uint8_t>(px[i] + ((a + b) >> 1));
        }
        break;
      case 4:
        for (std::size_t i = 0; i < rb; ++i) {
          const int a = i >= bpp ? px[i - bpp] : 0, b = prev ? prev[i] : 0;
          const int c = (i >= bpp && prev) ? prev[i - bpp] : 0;
          px[i] = static_cast<std::uint8_t>(px[i] + paeth(a, b, c));
        }
        break;
      default: return "bad PNG filter type";
    }
    prev = px;
    std::uint8_t* dst = out.data + static_cast<std::size_t>(y) * out.stride;
    if (out.format == PixelFormat::kDisparity16) {
      if (h.bit_depth != 16) return "disparity PNG must be 16-bit gray";
      for (int x = 0; x < h.width; ++x) {
        const std::uint16_t v = static_cast<std::uint16_t>((px[2 * x] << 8) | px[2 * x + 1]);
        std::memcpy(dst + 2 * x, &v, 2);
      }
    } else if (h.bit_depth != 8) {
      return "16-bit PNG where an 8-bit image is expected";
    } else if (out.format == PixelFormat::kMono8) {
      if (ch > 2) return "colour PNG where a gray image is expected";
      for (int x = 0; x < h.width; ++x) dst[x] = px[x * ch];
    } else {  // kBgr8
      if (ch < 3) return "gray PNG where a colour image is expected";
      for (int x = 0; x < h.width; ++x) {
        dst[3 * x] = px[x * ch + 2];
        dst[3 * x + 1] = px[x * ch + 1];
        dst[3 * x + 2] = px[x * ch];
      }
    }
  }
  return nullptr;
}

}  // namespace stereonav::hal::replay
