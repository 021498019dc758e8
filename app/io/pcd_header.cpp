// The PCD reader's header: the key lines up to DATA are parsed, then checked against each other
// (FIELDS / SIZE / TYPE / COUNT agree, x y z present, WIDTH * HEIGHT = POINTS) before a body reader
// (pcd_body.cpp) runs.
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pcd_parser.h"

namespace stereonav::io::pcd {

namespace {

// Per-field limits: SIZE is at most 8 (F8, I8, U8); COUNT bounds keep size arithmetic far from
// overflow whatever the header says (the largest PCL descriptors have COUNT in the hundreds).
constexpr std::uint64_t kMaxCount = 1u << 20;
constexpr std::uint64_t kMaxRecordBytes = 1u << 24;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

}  // namespace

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

PcdInfo Parser::run(cloud::PointCloud& out) {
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

}  // namespace stereonav::io::pcd
