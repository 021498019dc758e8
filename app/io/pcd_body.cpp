// The PCD reader's bodies: ascii lines (with or without '_' padding values), binary records, and
// binary_compressed field blocks (LZF); each checks the size the header promised before allocating.
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pcd_parser.h"
#include "stereonav/io/lzf.h"

namespace stereonav::io::pcd {

namespace {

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

}  // namespace

void Parser::read_ascii(cloud::PointCloud& out) {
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

void Parser::read_binary(cloud::PointCloud& out) {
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

void Parser::read_compressed(cloud::PointCloud& out) {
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

}  // namespace stereonav::io::pcd
