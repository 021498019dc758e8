// PGM reader (P5, P2) and P5 writer, after the Netpbm "pgm" format description; notes in
// docs/formats-map.md.
#include "stereonav/io/pgm.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace stereonav::io {

namespace {

// Whole-file read; false with a reason in *err.
bool read_bytes(const std::string& path, std::vector<std::uint8_t>* out, std::string* err) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    *err = "is a directory, not an image";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *err = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) {
    *err = "read error";
    return false;
  }
  return true;
}

bool is_ws(std::uint8_t c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

class PgmParser {
 public:
  PgmParser(const std::string& name, const std::uint8_t* data, std::size_t size)
      : name_(name), data_(data), size_(size) {}

  PgmImage run();

 private:
  [[noreturn]] void fail(const std::string& what) const { throw PgmError(name_ + ": " + what); }

  // Skips whitespace and comments: Netpbm treats '#' up to the end of the line as whitespace,
  // anywhere before the raster.
  void skip_space() {
    while (pos_ < size_) {
      if (data_[pos_] == '#') {
        while (pos_ < size_ && data_[pos_] != '\n' && data_[pos_] != '\r') ++pos_;
      } else if (is_ws(data_[pos_])) {
        ++pos_;
      } else {
        return;
      }
    }
  }
  // A decimal number of at most 9 digits (values beyond that are refused by the callers' limits).
  // `what` names the number in messages ("header width", "sample").
  void read_uint(const char* what, std::uint32_t* v) {
    skip_space();
    if (pos_ >= size_) fail(std::string("truncated: no ") + what);
    if (data_[pos_] < '0' || data_[pos_] > '9') {
      fail(std::string("bad ") + what + ": not a number (found byte " + std::to_string(data_[pos_]) + ")");
    }
    std::uint32_t x = 0;
    int digits = 0;
    while (pos_ < size_ && data_[pos_] >= '0' && data_[pos_] <= '9') {
      if (++digits > 9) fail(std::string("bad ") + what + ": too many digits");
      x = x * 10 + static_cast<std::uint32_t>(data_[pos_] - '0');
      ++pos_;
    }
    *v = x;
  }

  std::string name_;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

PgmImage PgmParser::run() {
  if (data_ == nullptr && size_ != 0) fail("null data");
  if (size_ < 2 || data_[0] != 'P' || (data_[1] != '5' && data_[1] != '2')) {
    fail("not a PGM file (expected magic 'P5' or 'P2')");
  }
  const bool plain = data_[1] == '2';
  pos_ = 2;
  if (pos_ < size_ && !is_ws(data_[pos_]) && data_[pos_] != '#') fail("bad header: no whitespace after the magic");
  std::uint32_t w = 0, h = 0, maxval = 0;
  read_uint("header width", &w);
  read_uint("header height", &h);
  read_uint("header maxval", &maxval);
  if (w == 0 || h == 0) fail("bad header: image is " + std::to_string(w) + " x " + std::to_string(h));
  if (w > static_cast<std::uint32_t>(kPgmMaxSide) || h > static_cast<std::uint32_t>(kPgmMaxSide)) {
    fail("image is " + std::to_string(w) + " x " + std::to_string(h) + ", above the reader's limit of " +
         std::to_string(kPgmMaxSide) + " per side");
  }
  if (maxval < 1 || maxval > 65535) fail("maxval " + std::to_string(maxval) + " out of range (1..65535)");

  // One whitespace character ends the header; a comment may sit before it.
  if (pos_ < size_ && data_[pos_] == '#') {
    while (pos_ < size_ && data_[pos_] != '\n' && data_[pos_] != '\r') ++pos_;
  }
  if (pos_ >= size_) fail("truncated: no pixel data after the header");
  if (!is_ws(data_[pos_])) fail("bad header: maxval is not followed by whitespace");
  ++pos_;

  PgmImage img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.maxval = static_cast<int>(maxval);
  const std::size_t n = static_cast<std::size_t>(w) * h;

  if (!plain) {
    const std::size_t bytes_per = maxval > 255 ? 2 : 1;
    const std::size_t need = n * bytes_per;
    if (size_ - pos_ < need) {
      fail("truncated: " + std::to_string(w) + " x " + std::to_string(h) + " pixels need " + std::to_string(need) +
           " bytes of data, the file has " + std::to_string(size_ - pos_));
    }
    img.pixels.resize(n);
    const std::uint8_t* p = data_ + pos_;
    for (std::size_t i = 0; i < n; ++i) {
      // 16-bit samples are big-endian (most significant byte first).
      const std::uint16_t v = bytes_per == 1 ? p[i] : static_cast<std::uint16_t>((p[2 * i] << 8) | p[2 * i + 1]);
      if (v > maxval) {
        fail("pixel " + std::to_string(i % w) + "," + std::to_string(i / w) + " is " + std::to_string(v) +
             ", above maxval " + std::to_string(maxval));
      }
      img.pixels[i] = v;
    }
    return img;
  }

  // Plain: every sample is a decimal number followed by whitespace; at least 2 bytes each but the last.
  --pos_;  // the separator after maxval is whitespace like any other here
  if (size_ - pos_ < 2 * n - 1) {
    fail("truncated: " + std::to_string(n) + " plain samples cannot fit in " + std::to_string(size_ - pos_) +
         " bytes");
  }
  img.pixels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    skip_space();
    if (pos_ >= size_) {
      fail("truncated: plain data holds " + std::to_string(i) + " samples, the header says " + std::to_string(n));
    }
    std::uint32_t v = 0;
    read_uint("sample", &v);
    if (v > maxval) {
      fail("pixel " + std::to_string(i % w) + "," + std::to_string(i / w) + " is " + std::to_string(v) +
           ", above maxval " + std::to_string(maxval));
    }
    img.pixels[i] = static_cast<std::uint16_t>(v);
  }
  return img;
}

}  // namespace

PgmImage parse_pgm(const std::uint8_t* data, std::size_t size, const std::string& name) {
  return PgmParser(name, data, size).run();
}

PgmImage read_pgm(const std::string& path) {
  std::string err;
  std::vector<std::uint8_t> bytes;
  if (!read_bytes(path, &bytes, &err)) throw PgmError(path + ": " + err);
  return parse_pgm(bytes.data(), bytes.size(), path);
}

std::string format_pgm(int width, int height, const std::uint8_t* gray, const std::string& comment) {
  if (width <= 0 || height <= 0) {
    throw PgmError("format_pgm: image is " + std::to_string(width) + " x " + std::to_string(height));
  }
  if (gray == nullptr) throw PgmError("format_pgm: null pixels");
  if (comment.find_first_of("\r\n") != std::string::npos) throw PgmError("format_pgm: comment holds a newline");
  std::string s = "P5\n";
  if (!comment.empty()) s += "# " + comment + "\n";
  s += std::to_string(width) + " " + std::to_string(height) + "\n255\n";
  s.append(reinterpret_cast<const char*>(gray), static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  return s;
}

void write_pgm(const std::string& path, int width, int height, const std::uint8_t* gray, const std::string& comment) {
  const std::string bytes = format_pgm(width, height, gray, comment);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw PgmError(path + ": cannot create: " + std::strerror(errno));
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw PgmError(path + ": write error");
}

}  // namespace stereonav::io
