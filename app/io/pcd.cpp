// PCD reader (x y z of ascii, binary and binary_compressed files) and writer; the format notes are in
// docs/formats-pcd.md.
#include "stereonav/io/pcd.h"

#include <sys/stat.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "stereonav/io/lzf.h"

// PCD binary data is the writer's memory image, and PCL runs on little-endian machines; the memcpy
// fast paths below rely on the host matching.
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "PCD binary I/O assumes a little-endian host");
#endif

namespace stereonav::io {

const char* to_string(PcdEncoding encoding) {
  switch (encoding) {
    case PcdEncoding::kAscii: return "ascii";
    case PcdEncoding::kBinary: return "binary";
    case PcdEncoding::kBinaryCompressed: return "binary_compressed";
  }
  return "unknown";
}

namespace {

// Per-field limits: SIZE is at most 8 (F8, I8, U8); COUNT bounds keep size arithmetic far from
// overflow whatever the header says (the largest PCL descriptors have COUNT in the hundreds).
constexpr std::uint64_t kMaxCount = 1u << 20;
constexpr std::uint64_t kMaxRecordBytes = 1u << 24;

struct Field {
  std::string name;
  unsigned size = 0;
  char type = 'F';
  std::uint64_t count = 1;
  std::uint64_t bytes() const { return size * count; }
};

class Parser {
 public:
  Parser(std::string name, const std::uint8_t* data, std::size_t size)
      : name_(std::move(name)), data_(data), size_(size) {}

  PcdInfo run(PointCloud& out);

 private:
  [[noreturn]] void fail(const std::string& what) const { throw PcdError(name_ + ": " + what); }

  void parse_header();
  void check_header();
  void read_ascii(PointCloud& out);
  void read_binary(PointCloud& out);
  void read_compressed(PointCloud& out);

  std::uint64_t parse_uint(std::string_view key, std::string_view tok) const;
  std::size_t field_index(const char* name) const;
  // The line starting at `pos` (without its '\n'); moves `pos` past it.
  std::string_view next_line(std::size_t& pos) const {
    const void* nl = std::memchr(data_ + pos, '\n', size_ - pos);
    const std::size_t end =
        nl != nullptr ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(nl) - data_) : size_;
    const std::string_view line(reinterpret_cast<const char*>(data_ + pos), end - pos);
    pos = end < size_ ? end + 1 : size_;
    return line;
  }

  std::string name_;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t data_off_ = 0;  // first byte after the DATA line
  std::size_t header_lines_ = 0;

  PcdInfo info_;
  std::vector<Field> fields_;
  bool have_fields_ = false, have_size_ = false, have_type_ = false, have_count_ = false;
  bool have_width_ = false, have_height_ = false, have_points_ = false, have_viewpoint_ = false;
  bool have_version_ = false;
  std::vector<unsigned> sizes_;
  std::vector<char> types_;
  std::vector<std::uint64_t> counts_;
  std::uint64_t width_ = 0, height_ = 1, points_ = 0;
  std::size_t xyz_[3] = {0, 0, 0};  // indices into fields_
  std::uint64_t record_bytes_ = 0;  // one point in binary: sum of size * count over all fields
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Splits one line on blanks (no allocation beyond the vector).
void split(std::string_view line, std::vector<std::string_view>& toks) {
  toks.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) toks.push_back(line.substr(start, i - start));
  }
}

std::string quoted(std::string_view s) {
  constexpr std::size_t kShown = 40;  // keep messages readable when the token is binary junk
  std::string r = "'";
  r.append(s.substr(0, kShown));
  if (s.size() > kShown) r += "...";
  return r + "'";
}

// Parses a whole token as a float/double (accepting a leading '+', "nan", "inf"). False if the
// token is not entirely a number or is out of range for T.
template <typename T>
bool parse_real(std::string_view tok, T& v) {
  if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const char* end = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), end, v, std::chars_format::general);
  return r.ec == std::errc() && r.ptr == end;
}

std::uint64_t Parser::parse_uint(std::string_view key, std::string_view tok) const {
  std::uint64_t v = 0;
  const char* end = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end) {
    fail("bad " + std::string(key) + " value " + quoted(tok) + " (expected a non-negative integer)");
  }
  return v;
}

std::size_t Parser::field_index(const char* name) const {
  std::size_t found = fields_.size();
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    if (fields_[i].name == name) {
      if (found != fields_.size()) fail(std::string("field '") + name + "' appears twice in FIELDS");
      found = i;
    }
  }
  return found;
}

void Parser::parse_header() {
  std::vector<std::string_view> toks;
  std::size_t pos = 0;
  auto once = [this](bool& seen, std::string_view key) {
    if (seen) fail("header key " + std::string(key) + " appears twice");
    seen = true;
  };
  while (pos < size_) {
    const std::string_view line = next_line(pos);
    ++header_lines_;

    split(line, toks);
    if (toks.empty() || toks[0][0] == '#') continue;
    const std::string_view key = toks[0];
    const std::size_t nvals = toks.size() - 1;
    const std::string where = " (header line " + std::to_string(header_lines_) + ")";

    if (key == "VERSION") {
      once(have_version_, key);
      if (nvals != 1) fail("VERSION needs one value" + where);
      const std::string_view v = toks[1];
      if (v != "0.7" && v != ".7" && v != "0.6" && v != ".6") {
        fail("unsupported VERSION " + quoted(v) + " (this reader handles 0.6 and 0.7)");
      }
      info_.version = std::string(v);
    } else if (key == "FIELDS") {
      once(have_fields_, key);
      if (nvals == 0) fail("FIELDS lists no fields" + where);
      for (std::size_t i = 1; i < toks.size(); ++i) {
        Field f;
        f.name = std::string(toks[i]);
        fields_.push_back(std::move(f));
      }
    } else if (key == "SIZE") {
      once(have_size_, key);
      for (std::size_t i = 1; i < toks.size(); ++i) {
        const std::uint64_t s = parse_uint(key, toks[i]);
        if (s != 1 && s != 2 && s != 4 && s != 8) fail("bad SIZE value " + quoted(toks[i]) + " (1, 2, 4 or 8)");
        sizes_.push_back(static_cast<unsigned>(s));
      }
    } else if (key == "TYPE") {
      once(have_type_, key);
      for (std::size_t i = 1; i < toks.size(); ++i) {
        const std::string_view t = toks[i];
        if (t.size() != 1 || (t[0] != 'F' && t[0] != 'I' && t[0] != 'U')) {
          fail("bad TYPE value " + quoted(t) + " (F, I or U)");
        }
        types_.push_back(t[0]);
      }
    } else if (key == "COUNT") {
      once(have_count_, key);
      for (std::size_t i = 1; i < toks.size(); ++i) {
        const std::uint64_t c = parse_uint(key, toks[i]);
        if (c == 0 || c > kMaxCount) fail("bad COUNT value " + quoted(toks[i]));
        counts_.push_back(c);
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      once(key == "WIDTH" ? have_width_ : key == "HEIGHT" ? have_height_ : have_points_, key);
      if (nvals != 1) fail(std::string(key) + " needs one value" + where);
      const std::uint64_t v = parse_uint(key, toks[1]);
      (key == "WIDTH" ? width_ : key == "HEIGHT" ? height_ : points_) = v;
    } else if (key == "VIEWPOINT") {
      once(have_viewpoint_, key);
      if (nvals != 7) fail("VIEWPOINT needs 7 values (tx ty tz qw qx qy qz), found " + std::to_string(nvals));
      for (std::size_t i = 0; i < 7; ++i) {
        if (!parse_real(toks[i + 1], info_.viewpoint[i])) fail("bad VIEWPOINT value " + quoted(toks[i + 1]));
      }
    } else if (key == "DATA") {
      if (nvals != 1) fail("DATA needs one value (ascii, binary or binary_compressed)" + where);
      const std::string_view d = toks[1];
      if (d == "ascii") {
        info_.encoding = PcdEncoding::kAscii;
      } else if (d == "binary") {
        info_.encoding = PcdEncoding::kBinary;
      } else if (d == "binary_compressed") {
        info_.encoding = PcdEncoding::kBinaryCompressed;
      } else {
        fail("unknown DATA type " + quoted(d) + " (expected ascii, binary or binary_compressed)");
      }
      data_off_ = pos;
      return;
    } else {
      fail("unknown header key " + quoted(key) + where);
    }
  }
  fail("no DATA line: not a PCD file, or the header is truncated");
}

void Parser::check_header() {
  if (!have_fields_) fail("header has no FIELDS line");
  const std::size_t n = fields_.size();
  if (!have_size_) fail("header has no SIZE line");
  if (sizes_.size() != n) {
    fail("SIZE lists " + std::to_string(sizes_.size()) + " values but FIELDS lists " + std::to_string(n));
  }
  if (have_type_ && types_.size() != n) {
    fail("TYPE lists " + std::to_string(types_.size()) + " values but FIELDS lists " + std::to_string(n));
  }
  if (have_count_ && counts_.size() != n) {
    fail("COUNT lists " + std::to_string(counts_.size()) + " values but FIELDS lists " + std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    Field& f = fields_[i];
    f.size = sizes_[i];
    f.type = have_type_ ? types_[i] : 'F';  // headers without TYPE predate integer fields
    f.count = have_count_ ? counts_[i] : 1;
    if (f.type == 'F' && f.size != 4 && f.size != 8) {
      fail("field '" + f.name + "' is TYPE F with SIZE " + std::to_string(f.size) + " (only 4 or 8)");
    }
    record_bytes_ += f.bytes();
    if (record_bytes_ > kMaxRecordBytes) fail("point record larger than " + std::to_string(kMaxRecordBytes) + " bytes");
  }

  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const std::size_t i = field_index(names[a]);
    if (i == n) fail(std::string("no '") + names[a] + "' field (FIELDS " + info_.fields + ")");
    const Field& f = fields_[i];
    if (f.type != 'F' || f.count != 1) {
      fail(std::string("field '") + names[a] + "' must be TYPE F with COUNT 1 (found TYPE " + f.type +
           " COUNT " + std::to_string(f.count) + ")");
    }
    xyz_[a] = i;
  }

  if (have_height_ && height_ == 0) fail("HEIGHT is 0 (an unorganized cloud has HEIGHT 1)");
  if (!have_width_ && !have_points_) fail("header has neither WIDTH nor POINTS");
  if (!have_width_) {
    width_ = points_;
    height_ = 1;
  }
  if (width_ > std::numeric_limits<std::uint32_t>::max() || height_ > std::numeric_limits<std::uint32_t>::max()) {
    fail("WIDTH/HEIGHT too large (" + std::to_string(width_) + " x " + std::to_string(height_) + ")");
  }
  const std::uint64_t wh = width_ * height_;  // both < 2^32: no overflow
  if (!have_points_) points_ = wh;
  if (points_ != wh) {
    fail("POINTS " + std::to_string(points_) + " != WIDTH * HEIGHT (" + std::to_string(width_) + " * " +
         std::to_string(height_) + ")");
  }
  if (points_ > kPcdMaxPoints) {
    fail("POINTS " + std::to_string(points_) + " exceeds the reader's limit of " + std::to_string(kPcdMaxPoints));
  }
  info_.width = static_cast<std::uint32_t>(width_);
  info_.height = static_cast<std::uint32_t>(height_);
  info_.points = static_cast<std::size_t>(points_);
}

PcdInfo Parser::run(PointCloud& out) {
  if (data_ == nullptr && size_ != 0) fail("null data");
  parse_header();
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    if (i > 0) info_.fields += ' ';
    info_.fields += fields_[i].name;
  }
  check_header();
  switch (info_.encoding) {
    case PcdEncoding::kAscii: read_ascii(out); break;
    case PcdEncoding::kBinary: read_binary(out); break;
    case PcdEncoding::kBinaryCompressed: read_compressed(out); break;
  }
  return info_;
}

void Parser::read_ascii(PointCloud& out) {
  const std::size_t remaining = size_ - data_off_;
  // Values per line with and without '_' padding fields: writers disagree on whether padding is
  // printed, so the first data line decides and every later line must match it.
  std::uint64_t tokens_all = 0, tokens_packed = 0;
  std::uint64_t tok_all[3] = {0, 0, 0}, tok_packed[3] = {0, 0, 0};  // index of x, y, z in a line
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      if (xyz_[a] == i) {
        tok_all[a] = tokens_all;
        tok_packed[a] = tokens_packed;
      }
    }
    tokens_all += fields_[i].count;
    if (fields_[i].name != "_") tokens_packed += fields_[i].count;
  }
  // Every value is at least one character and is followed by a separator except the very last, so
  // the file must hold 2 * POINTS * values - 1 bytes: check before allocating from the header.
  if (points_ > 0 && 2 * points_ * tokens_packed - 1 > remaining) {
    fail("truncated: header says " + std::to_string(points_) + " points of " + std::to_string(tokens_packed) +
         " values each, but only " + std::to_string(remaining) + " bytes of ascii data follow");
  }
  out.reserve_at_init(info_.points);
  out.resize(info_.points, info_.width, info_.height);
  float* dst[3] = {out.x(), out.y(), out.z()};

  std::vector<std::string_view> toks;
  std::uint64_t tokens = 0;        // values per line, fixed by the first data line
  const std::uint64_t* tok_of = tok_all;
  std::size_t pos = data_off_;
  std::size_t line_no = header_lines_;
  std::size_t point = 0;
  while (pos < size_) {
    const std::string_view line = next_line(pos);
    ++line_no;
    split(line, toks);
    if (toks.empty()) continue;  // blank lines carry no point
    if (point == info_.points) {
      fail("more ascii data than POINTS " + std::to_string(points_) + " (line " + std::to_string(line_no) + ")");
    }
    if (point == 0 && toks.size() == tokens_packed && tokens_packed != tokens_all) {
      tokens = tokens_packed;
      tok_of = tok_packed;
    } else if (point == 0) {
      tokens = tokens_all;
    }
    if (toks.size() != tokens) {
      fail("line " + std::to_string(line_no) + ": expected " + std::to_string(tokens) + " values, found " +
           std::to_string(toks.size()));
    }
    for (std::size_t t = 0; t < toks.size(); ++t) {
      int axis = -1;
      for (int a = 0; a < 3; ++a) {
        if (tok_of[a] == t) axis = a;
      }
      bool ok = true;
      if (axis >= 0) {
        float v = 0;
        ok = parse_real(toks[t], v);
        dst[axis][point] = v;
      } else {
        double d = 0;
        ok = parse_real(toks[t], d);  // other fields are skipped, but must still be numbers
      }
      if (!ok) fail("line " + std::to_string(line_no) + ": bad number " + quoted(toks[t]));
    }
    ++point;
  }
  if (point != info_.points) {
    fail("truncated: ascii data holds " + std::to_string(point) + " points, header says " + std::to_string(points_));
  }
}

// Copies one field for all points into `dst` as float, from `n` values `stride` bytes apart.
void copy_field(const std::uint8_t* src, std::size_t stride, unsigned size, std::size_t n, float* dst) {
  if (size == 4) {
    if (stride == 4) {
      std::memcpy(dst, src, n * 4);
      return;
    }
    for (std::size_t i = 0; i < n; ++i) std::memcpy(dst + i, src + i * stride, 4);
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      double d;
      std::memcpy(&d, src + i * stride, 8);
      dst[i] = static_cast<float>(d);
    }
  }
}

void Parser::read_binary(PointCloud& out) {
  const std::size_t remaining = size_ - data_off_;
  const std::uint64_t need = points_ * record_bytes_;  // < 1e8 * 2^24: no overflow
  if (need > remaining) {
    fail("truncated: header says " + std::to_string(need) + " bytes of binary data (" + std::to_string(points_) +
         " points x " + std::to_string(record_bytes_) + " bytes), file has " + std::to_string(remaining));
  }
  out.reserve_at_init(info_.points);
  out.resize(info_.points, info_.width, info_.height);
  if (info_.points == 0) return;
  float* dst[3] = {out.x(), out.y(), out.z()};
  for (int a = 0; a < 3; ++a) {
    std::uint64_t off = 0;
    for (std::size_t i = 0; i < xyz_[a]; ++i) off += fields_[i].bytes();
    copy_field(data_ + data_off_ + off, record_bytes_, fields_[xyz_[a]].size, info_.points, dst[a]);
  }
}

void Parser::read_compressed(PointCloud& out) {
  const std::size_t remaining = size_ - data_off_;
  if (remaining < 8) fail("truncated: binary_compressed data lacks its 8-byte size header");
  std::uint32_t comp = 0, raw = 0;
  std::memcpy(&comp, data_ + data_off_, 4);
  std::memcpy(&raw, data_ + data_off_ + 4, 4);
  if (comp > remaining - 8) {
    fail("truncated: compressed size is " + std::to_string(comp) + " bytes but only " +
         std::to_string(remaining - 8) + " follow");
  }
  // PCL leaves '_' padding fields out of the compressed layout; accept files that kept them too.
  std::uint64_t packed_bytes = 0;
  for (const Field& f : fields_) {
    if (f.name != "_") packed_bytes += f.bytes();
  }
  bool keep_padding = false;
  if (raw == points_ * packed_bytes) {
    keep_padding = false;
  } else if (raw == points_ * record_bytes_) {
    keep_padding = true;
  } else {
    fail("uncompressed size mismatch: file says " + std::to_string(raw) + " bytes, header implies " +
         std::to_string(points_ * packed_bytes) + " (" + std::to_string(points_) + " points x " +
         std::to_string(packed_bytes) + " bytes)");
  }
  if (static_cast<std::uint64_t>(raw) > static_cast<std::uint64_t>(comp) * kLzfMaxExpansion) {
    fail("corrupt LZF data: " + std::to_string(comp) + " compressed bytes cannot hold " + std::to_string(raw));
  }
  out.reserve_at_init(info_.points);
  out.resize(info_.points, info_.width, info_.height);
  if (raw == 0) return;

  std::unique_ptr<std::uint8_t[]> buf(new std::uint8_t[raw]);
  const std::size_t got = lzf_decompress(data_ + data_off_ + 8, comp, buf.get(), raw);
  if (got == 0) fail("corrupt LZF data (the stream is invalid or decompresses past " + std::to_string(raw) + " bytes)");
  if (got != raw) {
    fail("uncompressed size mismatch: LZF data decompressed to " + std::to_string(got) + " bytes, file says " +
         std::to_string(raw));
  }

  float* dst[3] = {out.x(), out.y(), out.z()};
  for (int a = 0; a < 3; ++a) {
    // Field blocks follow one another: each holds that field for all points.
    std::uint64_t off = 0;
    for (std::size_t i = 0; i < xyz_[a]; ++i) {
      if (keep_padding || fields_[i].name != "_") off += fields_[i].bytes() * points_;
    }
    const unsigned size = fields_[xyz_[a]].size;
    copy_field(buf.get() + off, size, size, info_.points, dst[a]);
  }
}

// ---- writer ------------------------------------------------------------------------------------

void append_u32(std::string& s, std::uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);
  s.append(b, 4);
}

void append_float(std::string& s, float v) {
  char buf[64];
  // Shortest text that parses back to the same float; NaN comes out as "nan" or "-nan".
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  s.append(buf, static_cast<std::size_t>(r.ptr - buf));
}

}  // namespace

PcdInfo parse_pcd(const std::uint8_t* data, std::size_t size, PointCloud& out) {
  return Parser("PCD", data, size).run(out);
}

PcdInfo read_pcd(const std::string& path, PointCloud& out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw PcdError(path + ": cannot open: " + std::strerror(errno));
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(f, &std::fclose);
  // fopen succeeds on a directory, whose "size" is then garbage: refuse anything but a file or pipe.
  struct stat st {};
  if (fstat(fileno(f), &st) != 0) throw PcdError(path + ": cannot stat: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw PcdError(path + ": is a directory, not a PCD file");
  std::vector<std::uint8_t> bytes;
  long len = -1;
  if (S_ISREG(st.st_mode) && std::fseek(f, 0, SEEK_END) == 0) {
    len = std::ftell(f);
    std::rewind(f);
  }
  if (len >= 0) {
    // A regular file: one read of its whole size into a buffer sized once.
    bytes.resize(static_cast<std::size_t>(len));
    const std::size_t n = std::fread(bytes.data(), 1, bytes.size(), f);
    bytes.resize(n);
  } else {
    // Not seekable (a pipe): read in chunks.
    std::uint8_t chunk[1 << 16];
    for (;;) {
      const std::size_t n = std::fread(chunk, 1, sizeof(chunk), f);
      bytes.insert(bytes.end(), chunk, chunk + n);
      if (n < sizeof(chunk)) break;
    }
  }
  if (std::ferror(f)) throw PcdError(path + ": read error: " + std::strerror(errno));
  return Parser(path, bytes.data(), bytes.size()).run(out);
}

std::string format_pcd(CloudView cloud, PcdEncoding encoding) {
  const std::size_t n = cloud.size;
  const std::uint32_t height = cloud.height == 0 ? 1 : cloud.height;
  const std::uint64_t width = (cloud.width == 0 && height == 1) ? n : cloud.width;
  if (width * height != n) {
    throw PcdError("write_pcd: view is " + std::to_string(width) + " x " + std::to_string(height) +
                   " but holds " + std::to_string(n) + " points");
  }
  if (n > kPcdMaxPoints) {
    throw PcdError("write_pcd: " + std::to_string(n) + " points exceeds the PCD limit of " +
                   std::to_string(kPcdMaxPoints));
  }
  if (n > 0 && (cloud.x == nullptr || cloud.y == nullptr || cloud.z == nullptr)) {
    throw PcdError("write_pcd: view has points but null coordinate arrays");
  }

  std::string s;
  s += "# .PCD v0.7 - Point Cloud Data file format\n";
  s += "VERSION 0.7\n";
  s += "FIELDS x y z\n";
  s += "SIZE 4 4 4\n";
  s += "TYPE F F F\n";
  s += "COUNT 1 1 1\n";
  s += "WIDTH " + std::to_string(width) + "\n";
  s += "HEIGHT " + std::to_string(height) + "\n";
  s += "VIEWPOINT 0 0 0 1 0 0 0\n";
  s += "POINTS " + std::to_string(n) + "\n";
  s += std::string("DATA ") + to_string(encoding) + "\n";

  switch (encoding) {
    case PcdEncoding::kAscii:
      s.reserve(s.size() + n * 30);
      for (std::size_t i = 0; i < n; ++i) {
        append_float(s, cloud.x[i]);
        s += ' ';
        append_float(s, cloud.y[i]);
        s += ' ';
        append_float(s, cloud.z[i]);
        s += '\n';
      }
      break;
    case PcdEncoding::kBinary: {
      const std::size_t start = s.size();
      s.resize(start + n * 12);
      char* p = &s[start];
      for (std::size_t i = 0; i < n; ++i, p += 12) {
        std::memcpy(p, cloud.x + i, 4);
        std::memcpy(p + 4, cloud.y + i, 4);
        std::memcpy(p + 8, cloud.z + i, 4);
      }
      break;
    }
    case PcdEncoding::kBinaryCompressed: {
      // Field-by-field layout: all x, then all y, then all z, compressed as one LZF stream.
      const std::size_t raw = n * 12;
      std::vector<std::uint8_t> soa(raw);
      if (n > 0) {
        std::memcpy(soa.data(), cloud.x, n * 4);
        std::memcpy(soa.data() + n * 4, cloud.y, n * 4);
        std::memcpy(soa.data() + n * 8, cloud.z, n * 4);
      }
      std::vector<std::uint8_t> comp(lzf_compress_bound(raw));
      const std::size_t c = raw == 0 ? 0 : lzf_compress(soa.data(), raw, comp.data(), comp.size());
      if (raw > 0 && c == 0) throw PcdError("write_pcd: LZF compression failed");
      append_u32(s, static_cast<std::uint32_t>(c));
      append_u32(s, static_cast<std::uint32_t>(raw));
      s.append(reinterpret_cast<const char*>(comp.data()), c);
      break;
    }
  }
  return s;
}

void write_pcd(const std::string& path, CloudView cloud, PcdEncoding encoding) {
  const std::string bytes = format_pcd(cloud, encoding);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw PcdError(path + ": cannot open for writing: " + std::strerror(errno));
  const std::size_t written = std::fwrite(bytes.data(), 1, bytes.size(), f);
  const int err = written == bytes.size() ? 0 : errno;
  if (std::fclose(f) != 0 || written != bytes.size()) {
    throw PcdError(path + ": write failed: " + std::strerror(err != 0 ? err : errno));
  }
}

}  // namespace stereonav::io
