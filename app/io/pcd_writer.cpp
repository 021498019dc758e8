// The PCD writer: x y z clouds as ascii, binary or binary_compressed (field blocks, one LZF
// stream), with PCL's header.
#include "stereonav/io/pcd.h"

#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "stereonav/io/lzf.h"

namespace stereonav::io {

namespace {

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

namespace {

// x y z, and a fourth field `label` (U4) when labels is not null.
std::string format_any(cloud::CloudView cloud, const std::uint32_t* labels, PcdEncoding encoding) {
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
  const bool L = labels != nullptr;
  const std::size_t stride = L ? 16 : 12;
  s += L ? "FIELDS x y z label\n" : "FIELDS x y z\n";
  s += L ? "SIZE 4 4 4 4\n" : "SIZE 4 4 4\n";
  s += L ? "TYPE F F F U\n" : "TYPE F F F\n";
  s += L ? "COUNT 1 1 1 1\n" : "COUNT 1 1 1\n";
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
        if (L) s += ' ' + std::to_string(labels[i]);
        s += '\n';
      }
      break;
    case PcdEncoding::kBinary: {
      const std::size_t start = s.size();
      s.resize(start + n * stride);
      char* p = &s[start];
      for (std::size_t i = 0; i < n; ++i, p += stride) {
        std::memcpy(p, cloud.x + i, 4);
        std::memcpy(p + 4, cloud.y + i, 4);
        std::memcpy(p + 8, cloud.z + i, 4);
        if (L) std::memcpy(p + 12, labels + i, 4);
      }
      break;
    }
    case PcdEncoding::kBinaryCompressed: {
      // Field-by-field layout: all x, then all y, then all z, compressed as one LZF stream.
      const std::size_t raw = n * stride;
      std::vector<std::uint8_t> soa(raw);
      if (n > 0) {
        std::memcpy(soa.data(), cloud.x, n * 4);
        std::memcpy(soa.data() + n * 4, cloud.y, n * 4);
        std::memcpy(soa.data() + n * 8, cloud.z, n * 4);
        if (L) std::memcpy(soa.data() + n * 12, labels, n * 4);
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

void write_bytes(const std::string& path, const std::string& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw PcdError(path + ": cannot open for writing: " + std::strerror(errno));
  const std::size_t written = std::fwrite(bytes.data(), 1, bytes.size(), f);
  const int err = written == bytes.size() ? 0 : errno;
  if (std::fclose(f) != 0 || written != bytes.size()) {
    throw PcdError(path + ": write failed: " + std::strerror(err != 0 ? err : errno));
  }
}

}  // namespace

std::string format_pcd(cloud::CloudView cloud, PcdEncoding encoding) { return format_any(cloud, nullptr, encoding); }
std::string format_labeled_pcd(cloud::CloudView cloud, const std::uint32_t* labels, PcdEncoding encoding) {
  if (cloud.size > 0 && labels == nullptr) throw PcdError("write_pcd: labelled cloud without labels");
  static const std::uint32_t kNone = 0;  // an empty cloud still gets the label field
  return format_any(cloud, labels == nullptr ? &kNone : labels, encoding);
}
void write_pcd(const std::string& path, cloud::CloudView cloud, PcdEncoding encoding) {
  write_bytes(path, format_pcd(cloud, encoding));
}
void write_labeled_pcd(const std::string& path, cloud::CloudView cloud, const std::uint32_t* labels, PcdEncoding encoding) {
  write_bytes(path, format_labeled_pcd(cloud, labels, encoding));
}

}  // namespace stereonav::io
