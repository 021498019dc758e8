// The PCD entry points: the encoding names, and the reader (x y z of ascii, binary and
// binary_compressed files) over memory or a file; the header is parsed in pcd_header.cpp, the
// bodies read in pcd_body.cpp, and files written in pcd_writer.cpp. The format notes are in
// docs/formats-pcd.md.
#include "stereonav/io/pcd.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "pcd_parser.h"

// PCD binary data is the writer's memory image, and PCL runs on little-endian machines; the memcpy
// fast paths of the reader (pcd_body.cpp) and the writer (pcd_writer.cpp) rely on the host matching.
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

PcdInfo parse_pcd(const std::uint8_t* data, std::size_t size, cloud::PointCloud& out) {
  return pcd::Parser("PCD", data, size).run(out);
}

PcdInfo read_pcd(const std::string& path, cloud::PointCloud& out) {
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
  return pcd::Parser(path, bytes.data(), bytes.size()).run(out);
}

}  // namespace stereonav::io
