// libFuzzer entry point: arbitrary bytes through the PCD parser and the LZF codec.
// Run: ./pcd_fuzz -max_len=65536 corpus/ (seed the corpus with small .pcd files of each encoding).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "stereonav/io/lzf.h"
#include "stereonav/io/pcd.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // 1. The parser must either fill a consistent cloud or throw PcdError; any other exception,
  //    crash or sanitizer report is a bug.
  stereonav::cloud::PointCloud cloud;
  try {
    const stereonav::io::PcdInfo info = stereonav::io::parse_pcd(data, size, cloud);
    if (cloud.size() != info.points || std::uint64_t{info.width} * info.height != info.points) std::abort();
  } catch (const stereonav::io::PcdError&) {
  }

  // 2. The same bytes as an LZF stream: the decoder must stay inside a buffer of any size.
  std::vector<std::uint8_t> out(size * 4 + 1);
  const std::size_t n = stereonav::io::lzf_decompress(data, size, out.data(), out.size());
  if (n > out.size()) std::abort();

  // 3. Compressing the bytes must round-trip exactly, within the documented bound.
  if (size > 0) {
    std::vector<std::uint8_t> comp(stereonav::io::lzf_compress_bound(size));
    const std::size_t c = stereonav::io::lzf_compress(data, size, comp.data(), comp.size());
    if (c == 0 || c > comp.size()) std::abort();
    std::vector<std::uint8_t> back(size);
    if (stereonav::io::lzf_decompress(comp.data(), c, back.data(), back.size()) != size) std::abort();
    if (std::memcmp(back.data(), data, size) != 0) std::abort();
  }
  return 0;
}
