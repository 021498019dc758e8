// Tests for the PNG reader/writer: files built here by an independent encoder (own CRC-32,
// Adler-32, stored deflate blocks and row filters) are decoded exactly; write -> read round trips;
// the written file's structure; every refusal.
#include "stereonav/io/png.h"
#include "stereonav/io/ros_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using stereonav::io::format_png;
using stereonav::io::kPngMaxSide;
using stereonav::io::parse_png;
using stereonav::io::PngError;
using stereonav::io::PngImage;
using stereonav::io::read_png;
using stereonav::io::write_png;

// ---- an independent minimal PNG encoder (PNG spec / RFC 1950 / RFC 1951 stored blocks) ---------

std::uint32_t ref_crc32(const std::string& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : bytes) {
    c ^= static_cast<std::uint8_t>(ch);
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t ref_adler32(const std::string& bytes) {
  std::uint32_t a = 1, b = 0;
  for (const char ch : bytes) {
    a = (a + static_cast<std::uint8_t>(ch)) % 65521u;
    b = (b + a) % 65521u;
  }
  return (b << 16) | a;
}

void put32(std::string& s, std::uint32_t v) {
  for (int sh = 24; sh >= 0; sh -= 8) s += static_cast<char>((v >> sh) & 0xFF);
}

std::uint32_t get32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<std::uint8_t>(s[at + i]);
  return v;
}

// A zlib stream of stored (uncompressed) deflate blocks.
std::string zlib_stored(const std::string& raw) {
  std::string z = "\x78\x01";
  std::size_t off = 0;
  do {
    const std::size_t n = raw.size() - off < 65535 ? raw.size() - off : 65535;
    const bool last = off + n == raw.size();
    z += static_cast<char>(last ? 1 : 0);
    z += static_cast<char>(n & 0xFF);
    z += static_cast<char>(n >> 8);
    z += static_cast<char>(~n & 0xFF);
    z += static_cast<char>((~n >> 8) & 0xFF);
    z.append(raw, off, n);
    off += n;
  } while (off < raw.size());
  put32(z, ref_adler32(raw));
  return z;
}

std::string chunk(const std::string& type, const std::string& data) {
  std::string c;
  put32(c, static_cast<std::uint32_t>(data.size()));
  const std::string body = type + data;
  c += body;
  put32(c, ref_crc32(body));
  return c;
}

std::string ihdr(std::uint32_t w, std::uint32_t h, int depth, int color, int interlace = 0, int compression = 0,
                 int filter = 0) {
  std::string d;
  put32(d, w);
  put32(d, h);
  d += static_cast<char>(depth);
  d += static_cast<char>(color);
  d += static_cast<char>(compression);
  d += static_cast<char>(filter);
  d += static_cast<char>(interlace);
  return chunk("IHDR", d);
}

const std::string kSig("\x89PNG\r\n\x1a\n", 8);

int color_type_for(int channels) { return channels == 1 ? 0 : channels == 2 ? 4 : channels == 3 ? 2 : 6; }

int ref_paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}

// Rows prefixed with their filter byte, row y filtered with filters[y % filters.size()].
std::string filtered_rows(const std::vector<std::uint8_t>& px, int w, int h, int ch, const std::vector<int>& filters) {
  const std::size_t rb = static_cast<std::size_t>(w) * ch;
  std::string out;
  for (int y = 0; y < h; ++y) {
    const int f = filters[static_cast<std::size_t>(y) % filters.size()];
    out += static_cast<char>(f);
    for (std::size_t i = 0; i < rb; ++i) {
      const int x = px[y * rb + i];
      const int a = i >= static_cast<std::size_t>(ch) ? px[y * rb + i - ch] : 0;
      const int b = y > 0 ? px[(y - 1) * rb + i] : 0;
      const int c = (y > 0 && i >= static_cast<std::size_t>(ch)) ? px[(y - 1) * rb + i - ch] : 0;
      const int pred = f == 0 ? 0 : f == 1 ? a : f == 2 ? b : f == 3 ? (a + b) / 2 : ref_paeth(a, b, c);
      out += static_cast<char>((x - pred) & 0xFF);
    }
  }
  return out;
}

struct Built {
  std::string before_idat;  // ancillary chunks to put between IHDR and IDAT
  std::string after_idat;   // ... and between the IDATs and IEND
  int idat_pieces = 1;
};

std::string build_png(const std::vector<std::uint8_t>& px, int w, int h, int ch, const std::vector<int>& filters,
                      const Built& opt = {}) {
  const std::string z = zlib_stored(filtered_rows(px, w, h, ch, filters));
  std::string s = kSig + ihdr(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h), 8, color_type_for(ch));
  s += opt.before_idat;
  const std::size_t piece = z.size() / static_cast<std::size_t>(opt.idat_pieces) + 1;
  for (std::size_t off = 0; off < z.size(); off += piece) s += chunk("IDAT", z.substr(off, piece));
  s += opt.after_idat;
  return s + chunk("IEND", "");
}

std::vector<std::uint8_t> random_pixels(int w, int h, int ch, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h * ch);
  for (auto& p : px) p = static_cast<std::uint8_t>(rng());
  return px;
}

std::vector<std::uint8_t> smooth_pixels(int w, int h, int ch) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h * ch);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < ch; ++c) {
        const double v = 127.5 + 127.0 * std::sin(0.021 * x * (c + 1) + 0.017 * y) * std::cos(0.013 * y - 0.007 * x);
        px[(static_cast<std::size_t>(y) * w + x) * ch + c] = static_cast<std::uint8_t>(v);
      }
    }
  }
  return px;
}

PngImage parse(const std::string& s) { return parse_png(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()); }

std::string parse_error(const std::string& s) {
  try {
    parse(s);
  } catch (const PngError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_PNG_ERROR(bytes, fragment)                                             \
  do {                                                                                \
    const std::string msg_ = parse_error(bytes);                                      \
    EXPECT_NE(msg_.find(fragment), std::string::npos) << "message: '" << msg_ << "'"; \
  } while (0)

void expect_pixels(const PngImage& img, int w, int h, int ch, const std::vector<std::uint8_t>& px) {
  ASSERT_EQ(img.width, w);
  ASSERT_EQ(img.height, h);
  ASSERT_EQ(img.channels, ch);
  ASSERT_EQ(img.pixels.size(), px.size());
  for (std::size_t i = 0; i < px.size(); ++i) ASSERT_EQ(img.pixels[i], px[i]) << "byte " << i;
}

std::string temp_path(const std::string& stem) {
  static int counter = 0;
  return (fs::path(::testing::TempDir()) /
          (stem + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".png"))
      .string();
}

// A valid 6 x 4 gray file from the reference encoder, for the error tests to damage.
std::string small_gray() { return build_png(random_pixels(6, 4, 1, 3), 6, 4, 1, {0, 1, 2, 4}); }

// ---- reading -----------------------------------------------------------------------------------

TEST(PngRead, EveryColourTypeAndFilterDecodesExactly) {
  for (int ch = 1; ch <= 4; ++ch) {
    const int w = 13, h = 11;
    const std::vector<std::uint8_t> px = random_pixels(w, h, ch, 100 + ch);
    Built opt;
    opt.idat_pieces = 3;  // the zlib stream split over several IDAT chunks
    const PngImage img = parse(build_png(px, w, h, ch, {0, 1, 2, 3, 4}, opt));
    SCOPED_TRACE("channels " + std::to_string(ch));
    expect_pixels(img, w, h, ch, px);
  }
}

TEST(PngRead, SmoothImagesDecodeWithEachSingleFilter) {
  // Smooth data makes Average and Paeth pick different predictors across the row.
  const std::vector<std::uint8_t> px = smooth_pixels(40, 30, 3);
  for (int f = 0; f <= 4; ++f) {
    SCOPED_TRACE("filter " + std::to_string(f));
    expect_pixels(parse(build_png(px, 40, 30, 3, {f})), 40, 30, 3, px);
  }
}

TEST(PngRead, AccessorIndexesRowsFromTheTop) {
  std::vector<std::uint8_t> px = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};  // 2 x 2 RGB
  const PngImage img = parse(build_png(px, 2, 2, 3, {0}));
  EXPECT_EQ(img.at(0, 0, 0), 1);
  EXPECT_EQ(img.at(1, 0, 2), 6);
  EXPECT_EQ(img.at(0, 1, 1), 8);
}

TEST(PngRead, AncillaryChunksAndATruecolourPaletteAreSkipped) {
  const std::vector<std::uint8_t> px = random_pixels(5, 5, 3, 9);
  Built opt;
  opt.before_idat = chunk("gAMA", std::string("\0\0\xb1\x8f", 4)) + chunk("tEXt", std::string("Comment\0hi", 10)) +
                    chunk("PLTE", std::string(6, '\x10'));
  opt.after_idat = chunk("tIME", std::string(7, '\x01'));
  expect_pixels(parse(build_png(px, 5, 5, 3, {4}, opt)), 5, 5, 3, px);
}

TEST(PngRead, BytesAfterIendAreIgnored) {
  const std::vector<std::uint8_t> px = random_pixels(6, 4, 1, 3);
  expect_pixels(parse(small_gray() + "trailing junk"), 6, 4, 1, px);
}

// ---- formats beyond 8-bit truecolour: palettes, transparency, bit depths, interlacing -----------

// Rows of raw samples (each `depth` bits, packed MSB first below 8, big-endian at 16) of the
// given sub-image, each row prefixed with filter 0.
std::string raw_rows(const std::vector<std::uint32_t>& samples, int w, int h, int spp, int depth) {
  std::string out;
  for (int y = 0; y < h; ++y) {
    out += '\0';
    std::uint32_t acc = 0;
    int bits = 0;
    for (int i = 0; i < w * spp; ++i) {
      const std::uint32_t v = samples[static_cast<std::size_t>(y) * w * spp + i];
      if (depth == 16) {
        out += static_cast<char>(v >> 8);
        out += static_cast<char>(v & 0xFF);
        continue;
      }
      acc = (acc << depth) | v;
      bits += depth;
      if (bits == 8) {
        out += static_cast<char>(acc);
        acc = 0;
        bits = 0;
      }
    }
    if (bits > 0) out += static_cast<char>(acc << (8 - bits));
  }
  return out;
}

std::string png_of(const std::vector<std::uint32_t>& samples, int w, int h, int spp, int depth, int color,
                   const std::string& extra = "", bool adam7 = false) {
  std::string data;
  if (!adam7) {
    data = raw_rows(samples, w, h, spp, depth);
  } else {  // the seven Adam7 passes, each a sub-image of its own rows (W3C PNG, 8.2)
    const int pass[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4}, {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
    for (const auto& p : pass) {
      std::vector<std::uint32_t> sub;
      int pw = 0, ph = 0;
      for (int y = p[1]; y < h; y += p[3], ++ph) {
        pw = 0;
        for (int x = p[0]; x < w; x += p[2], ++pw)
          for (int c = 0; c < spp; ++c) sub.push_back(samples[(static_cast<std::size_t>(y) * w + x) * spp + c]);
      }
      if (pw > 0 && ph > 0) data += raw_rows(sub, pw, ph, spp, depth);
    }
  }
  return kSig + ihdr(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h), depth, color, adam7 ? 1 : 0) + extra +
         chunk("IDAT", zlib_stored(data)) + chunk("IEND", "");
}

std::vector<std::uint32_t> random_samples(std::size_t n, std::uint32_t max, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint32_t> v(n);
  for (auto& x : v) x = rng() % (max + 1);
  return v;
}

TEST(PngFormats, PaletteImagesGiveTheirColoursAtEveryIndexDepth) {
  const std::string plte("\x00\x00\x00\xff\xff\xff\xcd\xcd\xcd\x10\x20\x30", 12);  // black, white, 205 gray, a colour
  for (int depth : {2, 4, 8}) {
    SCOPED_TRACE("depth " + std::to_string(depth));
    const int w = 7, h = 5;
    const std::vector<std::uint32_t> idx = random_samples(static_cast<std::size_t>(w) * h, 3, 5u + depth);
    const PngImage img = parse(png_of(idx, w, h, 1, depth, 3, chunk("PLTE", plte)));
    ASSERT_EQ(img.channels, 3);
    for (std::size_t i = 0; i < idx.size(); ++i)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(img.pixels[i * 3 + c], static_cast<std::uint8_t>(plte[idx[i] * 3 + c])) << i;
  }
}

TEST(PngFormats, TransparencyBecomesAnAlphaChannel) {
  const std::string plte("\x00\x00\x00\xff\xff\xff\xcd\xcd\xcd", 9);
  const std::vector<std::uint32_t> idx = {0, 1, 2, 2, 1, 0};
  const PngImage pal = parse(png_of(idx, 3, 2, 1, 8, 3, chunk("PLTE", plte) + chunk("tRNS", std::string("\xff\x00", 2))));
  ASSERT_EQ(pal.channels, 4);  // palette entry 1 transparent, the rest opaque
  for (std::size_t i = 0; i < idx.size(); ++i) EXPECT_EQ(pal.pixels[i * 4 + 3], idx[i] == 1 ? 0 : 255) << i;
  const std::vector<std::uint32_t> gray = {7, 8, 9, 7};
  const PngImage g = parse(png_of(gray, 2, 2, 1, 8, 0, chunk("tRNS", std::string("\x00\x07", 2))));
  ASSERT_EQ(g.channels, 2);  // gray 7 is the transparent value
  for (std::size_t i = 0; i < gray.size(); ++i) {
    EXPECT_EQ(g.pixels[i * 2], gray[i]);
    EXPECT_EQ(g.pixels[i * 2 + 1], gray[i] == 7 ? 0 : 255);
  }
}

TEST(PngFormats, LowBitDepthGrayIsScaledToEightBits) {
  const std::vector<std::uint32_t> bits = random_samples(9 * 3, 1, 2);
  const PngImage img = parse(png_of(bits, 9, 3, 1, 1, 0));
  ASSERT_EQ(img.channels, 1);
  for (std::size_t i = 0; i < bits.size(); ++i) EXPECT_EQ(img.pixels[i], bits[i] ? 255 : 0) << i;
}

TEST(PngFormats, SixteenBitSamplesAreRoundedToEightBits) {
  const std::vector<std::uint32_t> gray = random_samples(11 * 4, 65535, 3);
  const PngImage g = parse(png_of(gray, 11, 4, 1, 16, 0));
  ASSERT_EQ(g.channels, 1);
  for (std::size_t i = 0; i < gray.size(); ++i) EXPECT_EQ(g.pixels[i], (gray[i] * 255 + 32767) / 65535) << i;
  // RGBA with alpha: the colour comes back un-premultiplied (within one step at alpha >= 1/2).
  std::vector<std::uint32_t> rgba = random_samples(6 * 5 * 4, 65535, 4);
  for (std::size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 32768 + rgba[i] / 2;
  const PngImage c = parse(png_of(rgba, 6, 5, 4, 16, 6));
  ASSERT_EQ(c.channels, 4);
  for (std::size_t i = 0; i < rgba.size(); ++i) {
    EXPECT_NEAR(c.pixels[i], (rgba[i] * 255 + 32767) / 65535, 1) << i;
  }
  // And our own 16-bit writer (disparity images) reads back the same way.
  std::vector<std::uint16_t> d(13 * 7);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<std::uint16_t>(i * 719);
  const std::string w16 = stereonav::io::format_png16(13, 7, d.data());
  const PngImage r = parse(w16);
  for (std::size_t i = 0; i < d.size(); ++i) EXPECT_EQ(r.pixels[i], (d[i] * 255u + 32767u) / 65535u) << i;
}

TEST(PngFormats, InterlacedImagesDecodeLikeTheirPlainCopies) {
  for (int ch : {1, 3, 4}) {
    SCOPED_TRACE("channels " + std::to_string(ch));
    const int w = 13, h = 11;  // not a multiple of 8: every pass partly filled
    const std::vector<std::uint32_t> px = random_samples(static_cast<std::size_t>(w) * h * ch, 255, 20u + ch);
    const int color = color_type_for(ch);
    const PngImage a = parse(png_of(px, w, h, ch, 8, color, "", true));
    const PngImage b = parse(png_of(px, w, h, ch, 8, color));
    ASSERT_EQ(a.channels, ch);
    EXPECT_EQ(a.pixels, b.pixels);
    for (std::size_t i = 0; i < px.size(); ++i) ASSERT_EQ(a.pixels[i], px[i]) << i;
  }
}

// The map images nav2's map_server reads and ours used to refuse: GIMP's indexed export (a
// palette), 16-bit gray, interlaced; each loads to the cells its pixel values say.
TEST(RosMapPng, PaletteSixteenBitAndInterlacedMapImagesLoad) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("rosmap_png_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto load = [&](const std::string& name, const std::string& png) {
    std::FILE* f = std::fopen((dir / name).string().c_str(), "wb");
    std::fwrite(png.data(), 1, png.size(), f);
    std::fclose(f);
    std::FILE* y = std::fopen((dir / (name + ".yaml")).string().c_str(), "w");
    std::fprintf(y, "image: %s\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
                 name.c_str());
    std::fclose(y);
    stereonav::map::StateGrid g;
    stereonav::io::load_ros_map((dir / (name + ".yaml")).string(), &g);
    std::vector<stereonav::map::CellState> top;  // row 0 of the image first
    for (int j = g.geometry().height - 1; j >= 0; --j)
      for (int i = 0; i < g.geometry().width; ++i) top.push_back(g.at(i, j));
    return top;
  };
  using C = stereonav::map::CellState;
  const std::vector<C> want = {C::kOccupied, C::kFree, C::kUnknown, C::kFree, C::kOccupied, C::kUnknown};
  // Palette: 0 black (occupied), 1 white-ish 254 (free), 2 gray 205 (unknown).
  const std::string plte("\x00\x00\x00\xfe\xfe\xfe\xcd\xcd\xcd", 9);
  EXPECT_EQ(load("pal.png", png_of({0, 1, 2, 1, 0, 2}, 3, 2, 1, 8, 3, chunk("PLTE", plte))), want);
  EXPECT_EQ(load("pal4.png", png_of({0, 1, 2, 1, 0, 2}, 3, 2, 1, 4, 3, chunk("PLTE", plte))), want);
  EXPECT_EQ(load("g16.png", png_of({0, 65278, 52685, 65278, 0, 52685}, 3, 2, 1, 16, 0)), want);
  EXPECT_EQ(load("adam7.png", png_of({0, 254, 205, 254, 0, 205}, 3, 2, 1, 8, 0, "", true)), want);
  fs::remove_all(dir);
}

// ---- writing -----------------------------------------------------------------------------------

TEST(PngWrite, RoundTripGivesTheSamePixelsForEveryChannelCount) {
  const int sizes[][2] = {{1, 1}, {5, 3}, {64, 48}, {301, 203}};
  for (int ch = 1; ch <= 4; ++ch) {
    for (const auto& sz : sizes) {
      for (const bool smooth : {false, true}) {
        const std::vector<std::uint8_t> px =
            smooth ? smooth_pixels(sz[0], sz[1], ch) : random_pixels(sz[0], sz[1], ch, 7u * ch);
        SCOPED_TRACE(std::to_string(ch) + " channels, " + std::to_string(sz[0]) + " x " + std::to_string(sz[1]) +
                     (smooth ? " smooth" : " random"));
        expect_pixels(parse(format_png(sz[0], sz[1], ch, px.data())), sz[0], sz[1], ch, px);
      }
    }
  }
}

TEST(PngWrite, FileFollowsTheChunkLayoutWithValidCrcs) {
  const std::vector<std::uint8_t> px = random_pixels(7, 3, 3, 5);
  const std::string s = format_png(7, 3, 3, px.data());
  ASSERT_EQ(s.substr(0, 8), kSig);
  std::size_t pos = 8;
  std::vector<std::string> types;
  while (pos < s.size()) {
    ASSERT_LE(pos + 12, s.size());
    const std::uint32_t len = get32(s, pos);
    ASSERT_LE(pos + 12 + len, s.size());
    const std::string type = s.substr(pos + 4, 4);
    EXPECT_EQ(get32(s, pos + 8 + len), ref_crc32(s.substr(pos + 4, 4 + len))) << "chunk " << type;
    if (type == "IHDR") {
      ASSERT_EQ(len, 13u);
      EXPECT_EQ(get32(s, pos + 8), 7u);
      EXPECT_EQ(get32(s, pos + 12), 3u);
      EXPECT_EQ(s[pos + 16], 8);   // bit depth
      EXPECT_EQ(s[pos + 17], 2);   // colour type RGB
      EXPECT_EQ(s[pos + 20], 0);   // not interlaced
    }
    if (type == "IDAT" && types.back() == "IHDR") {
      const int cmf = static_cast<std::uint8_t>(s[pos + 8]), flg = static_cast<std::uint8_t>(s[pos + 9]);
      EXPECT_EQ(cmf & 0x0F, 8);  // deflate
      EXPECT_EQ((cmf * 256 + flg) % 31, 0);
    }
    types.push_back(type);
    pos += 12 + len;
  }
  ASSERT_GE(types.size(), 3u);
  EXPECT_EQ(types.front(), "IHDR");
  EXPECT_EQ(types.back(), "IEND");
}

TEST(PngWrite, ColourTypeFollowsTheChannelCount) {
  const std::uint8_t px[16] = {};
  const int expected[] = {0, 4, 2, 6};
  for (int ch = 1; ch <= 4; ++ch) EXPECT_EQ(format_png(2, 2, ch, px)[8 + 8 + 9], expected[ch - 1]) << ch;
}

TEST(PngWrite, FilteringMakesSmoothImagesSmall) {
  // A plane of slowly changing gray: row filters turn it into near-constant bytes. Without them
  // deflate sees every row as new data.
  const int w = 512, h = 512;
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) px[static_cast<std::size_t>(y) * w + x] = static_cast<std::uint8_t>((x * 3 + y * 5) / 7);
  }
  const std::string s = format_png(w, h, 1, px.data());
  RecordProperty("smooth_512x512_bytes", std::to_string(s.size()));
  EXPECT_LT(s.size(), px.size() / 100);
}

TEST(PngWrite, FilesRoundTripThroughDisk) {
  const std::string path = temp_path("rgb");
  const std::vector<std::uint8_t> px = smooth_pixels(33, 17, 3);
  write_png(path, 33, 17, 3, px.data());
  expect_pixels(read_png(path), 33, 17, 3, px);
  std::error_code ec;
  fs::remove(path, ec);
}

TEST(PngWrite, BadArgumentsAreRefused) {
  const std::uint8_t px[4] = {};
  EXPECT_THROW(format_png(0, 1, 1, px), PngError);
  EXPECT_THROW(format_png(1, -1, 1, px), PngError);
  EXPECT_THROW(format_png(1, 1, 5, px), PngError);
  EXPECT_THROW(format_png(1, 1, 0, px), PngError);
  EXPECT_THROW(format_png(1, 1, 1, nullptr), PngError);
}

TEST(PngWrite, UnwritablePathIsNamed) {
  const std::uint8_t px[1] = {0};
  try {
    write_png("/no/such/dir/out.png", 1, 1, 1, px);
    FAIL() << "expected PngError";
  } catch (const PngError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/dir/out.png: cannot create"), std::string::npos) << e.what();
  }
}

// ---- errors ------------------------------------------------------------------------------------

TEST(PngErrors, MissingFileIsNamed) {
  try {
    read_png("/no/such/map.png");
    FAIL() << "expected PngError";
  } catch (const PngError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/map.png: cannot open"), std::string::npos) << e.what();
  }
}

TEST(PngErrors, ErrorsFromFilesStartWithThePath) {
  const std::string path = temp_path("bad");
  std::string s = small_gray();
  s[s.size() - 20] ^= 0x40;
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fwrite(s.data(), 1, s.size(), f);
    std::fclose(f);
  }
  try {
    read_png(path);
    FAIL() << "expected PngError";
  } catch (const PngError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
  }
  std::error_code ec;
  fs::remove(path, ec);
}

TEST(PngErrors, NotAPngFile) {
  EXPECT_PNG_ERROR("", "bad signature");
  EXPECT_PNG_ERROR("GIF89a\0\0\0\0\0\0", "bad signature");
  EXPECT_PNG_ERROR("P5\n2 2\n255\n\0\0\0\0", "bad signature");
}

TEST(PngErrors, BadCrcIsReportedWithTheChunk) {
  std::string s = small_gray();
  const std::size_t idat = s.find("IDAT");
  std::string bad_data = s;
  bad_data[idat + 6] ^= 0x01;  // a byte of the zlib stream
  EXPECT_PNG_ERROR(bad_data, "IDAT: CRC error");
  std::string bad_crc = s;
  bad_crc[8 + 8 + 13] ^= 0x80;  // IHDR's CRC
  EXPECT_PNG_ERROR(bad_crc, "IHDR: CRC error");
}

TEST(PngErrors, InvalidHeadersAreRefused) {
  const std::string z = chunk("IDAT", zlib_stored(std::string(5, '\0'))) + chunk("IEND", "");
  // libpng's words (PNG: ...), each refusal a PngError naming the file.
  EXPECT_PNG_ERROR(kSig + ihdr(2, 2, 16, 3) + z, "Invalid IHDR data");  // no 16-bit palette
  EXPECT_PNG_ERROR(kSig + ihdr(2, 2, 3, 0) + z, "Invalid IHDR data");
  EXPECT_PNG_ERROR(kSig + ihdr(2, 2, 8, 5) + z, "Invalid IHDR data");
  EXPECT_PNG_ERROR(kSig + ihdr(2, 2, 8, 0, 2) + z, "Invalid IHDR data");       // interlace method 2
  EXPECT_PNG_ERROR(kSig + ihdr(2, 2, 8, 0, 0, 1) + z, "Invalid IHDR data");    // compression method 1
  EXPECT_PNG_ERROR(kSig + ihdr(2, 2, 8, 0, 0, 0, 1) + z, "Invalid IHDR data");  // filter method 1
  EXPECT_PNG_ERROR(kSig + ihdr(0, 2, 8, 0) + z, "Invalid IHDR data");
  EXPECT_PNG_ERROR(kSig + chunk("IHDR", std::string(12, '\1')) + z, "IHDR: invalid");
  EXPECT_PNG_ERROR(kSig + chunk("tEXt", "a") + ihdr(2, 2, 8, 0) + z, "missing IHDR");
  EXPECT_PNG_ERROR(kSig + ihdr(2, 2, 8, 0) + ihdr(2, 2, 8, 0) + z, "IHDR: out of place");
  EXPECT_PNG_ERROR(kSig + ihdr(3, 2, 8, 3) + chunk("IDAT", zlib_stored(std::string(8, '\0'))) + chunk("IEND", ""),
                   "Missing PLTE before IDAT");
}

TEST(PngErrors, ImagesAboveTheSideLimitAreRefusedBeforeDecoding) {
  const std::string z = chunk("IDAT", zlib_stored(std::string(5, '\0'))) + chunk("IEND", "");
  EXPECT_PNG_ERROR(kSig + ihdr(kPngMaxSide + 1, 1, 8, 0) + z, "above the reader's limit of 20000");
  EXPECT_PNG_ERROR(kSig + ihdr(1, kPngMaxSide + 1, 8, 6) + z, "above the reader's limit");
  // Within the limit but far more pixels than the data can hold: refused before allocating 1.6 GB.
  EXPECT_PNG_ERROR(kSig + ihdr(kPngMaxSide, kPngMaxSide, 8, 6) + z, "cannot hold");
  // The same for a 1-bit palette image, whose pixels expand 32-fold into RGBA: judged by its own
  // raw size (50 MB), not by the output's.
  EXPECT_PNG_ERROR(kSig + ihdr(kPngMaxSide, kPngMaxSide, 1, 3) + chunk("PLTE", std::string(6, '\0')) + z, "cannot hold");
}

TEST(PngErrors, ChunkStructureErrors) {
  const std::string head = kSig + ihdr(2, 2, 8, 0);
  EXPECT_PNG_ERROR(head + chunk("IEND", ""), "IEND: out of place");  // no image data
  const std::string idat = chunk("IDAT", zlib_stored(std::string(6, '\0')));
  EXPECT_PNG_ERROR(head + chunk("ABCD", "x") + idat + chunk("IEND", ""), "ABCD: unhandled critical chunk");
  std::string bad_type = head + idat + chunk("IEND", "");
  bad_type[8 + 25 + 4] = '1';
  EXPECT_PNG_ERROR(bad_type, "invalid chunk type");
  std::string huge = head;
  put32(huge, 0x80000000u);
  huge += "IDAT";
  EXPECT_PNG_ERROR(huge + std::string(8, '\0'), "out of range");
}

TEST(PngErrors, BadFilterTypeIsRefused) {
  std::string rows = filtered_rows(random_pixels(3, 4, 1, 1), 3, 4, 1, {0});
  rows[2 * 4] = 5;  // row 2's filter byte
  EXPECT_PNG_ERROR(kSig + ihdr(3, 4, 8, 0) + chunk("IDAT", zlib_stored(rows)) + chunk("IEND", ""),
                   "bad adaptive filter value");
}

TEST(PngErrors, TooLittleOrCorruptImageDataIsRefused) {
  const std::string rows = filtered_rows(random_pixels(3, 4, 1, 1), 3, 4, 1, {0});  // 16 bytes
  const std::string head = kSig + ihdr(3, 4, 8, 0);
  const std::string end = chunk("IEND", "");
  EXPECT_PNG_ERROR(head + chunk("IDAT", zlib_stored(rows.substr(0, 12))) + end, "Not enough image data");
  const std::string z = zlib_stored(rows);
  EXPECT_PNG_ERROR(head + chunk("IDAT", z.substr(0, 10)) + end, "Not enough image data");
  std::string bad_adler = z;
  bad_adler[bad_adler.size() - 1] ^= 0x01;
  EXPECT_PNG_ERROR(head + chunk("IDAT", bad_adler) + end, "incorrect data check");
  EXPECT_PNG_ERROR(head + chunk("IDAT", "\x78\x01\xff\xff\xff") + end, "invalid block type");
}

TEST(PngErrors, EveryTruncationFailsCleanlyOrGivesTheWholeImage) {
  // libpng, like most readers, accepts a file cut after its image data (no IEND): then the pixels
  // must be the whole, exact image; anywhere earlier a PngError.
  const std::string full = small_gray();
  const PngImage whole = parse(full);
  int accepted = 0;
  for (std::size_t len = 0; len < full.size(); ++len) {
    const std::string cut = full.substr(0, len);
    if (parse_error(cut).empty()) {
      EXPECT_EQ(parse(cut).pixels, whole.pixels) << "cut at " << len;
      EXPECT_GE(len, full.size() - 12) << "only the IEND chunk may be missing";
      ++accepted;
    }
  }
  EXPECT_LE(accepted, 12);
}

// Rewrites every chunk's CRC to match its (possibly damaged) contents, while the lengths hold up.
void fix_crcs(std::string& s) {
  std::size_t pos = 8;
  while (pos + 12 <= s.size()) {
    const std::uint32_t len = get32(s, pos);
    if (len > s.size() - pos - 12) return;
    const std::uint32_t crc = ref_crc32(s.substr(pos + 4, 4 + len));
    for (int i = 0; i < 4; ++i) s[pos + 8 + len + i] = static_cast<char>(crc >> (24 - 8 * i));
    pos += 12 + len;
  }
}

TEST(PngErrors, RandomCorruptionBehindValidCrcsFailsCleanly) {
  // Our writer's output (real deflate) damaged at random, CRCs fixed so the damage reaches IHDR
  // checks, inflate and unfiltering: a PngError or a consistent image, never a crash or an
  // out-of-bounds access (the sanitizer build checks the latter).
  const std::vector<std::uint8_t> px = smooth_pixels(20, 9, 4);
  const std::string full = format_png(20, 9, 4, px.data());
  std::mt19937 rng(11);
  int decoded = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string bad = full;
    for (int k = 0; k < 2; ++k) bad[8 + rng() % (bad.size() - 8)] = static_cast<char>(rng());
    fix_crcs(bad);
    try {
      const PngImage img = parse(bad);
      EXPECT_EQ(img.pixels.size(), static_cast<std::size_t>(img.width) * img.height * img.channels);
      ++decoded;
    } catch (const PngError&) {
    }
  }
  RecordProperty("decoded_after_damage", std::to_string(decoded));
}

}  // namespace
