// Writes a sample MCAP file with stereonav's writer for the @mcap/core reader test
// (mcap_reader_test.mjs): 3 JSON channels, 300 messages (message i on channel i % 3, log time
// 1e9 + i * 1e6 ns, body {"i": i, "pad": "..."}), zstd chunks of 16 KiB so there are many.
//   mcap_sample OUT.mcap
#include <cstdio>
#include <string>

#include "stereonav/io/mcap_writer.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: mcap_sample OUT.mcap\n");
    return 2;
  }
  stereonav::io::McapLimits limits;
  limits.chunk_bytes = 16384;
  stereonav::io::McapWriter w;
  if (!w.open(argv[1], "", limits)) {
    std::fprintf(stderr, "%s\n", w.error().c_str());
    return 1;
  }
  const std::uint16_t schema = w.add_schema(
      "stereonav.Sample", "jsonschema",
      R"({"type":"object","properties":{"i":{"type":"integer"},"pad":{"type":"string"}}})");
  const std::uint16_t ch[3] = {w.add_channel(schema, "/sample/a", "json"), w.add_channel(schema, "/sample/b", "json"),
                               w.add_channel(schema, "/sample/c", "json")};
  for (int i = 0; i < 300; ++i) {
    const std::string body =
        "{\"i\":" + std::to_string(i) + ",\"pad\":\"" + std::string(static_cast<std::size_t>(i * 37 % 700), 'x') + "\"}";
    const std::uint64_t t = 1000000000ull + static_cast<std::uint64_t>(i) * 1000000ull;
    if (!w.write(ch[i % 3], t, t, body.data(), body.size())) {
      std::fprintf(stderr, "write %d: %s\n", i, w.error().c_str());
      return 1;
    }
  }
  if (!w.close()) {
    std::fprintf(stderr, "%s\n", w.error().c_str());
    return 1;
  }
  std::printf("wrote %s: %llu messages, %u chunks, %llu bytes\n", argv[1],
              static_cast<unsigned long long>(w.counts().messages), w.counts().chunks,
              static_cast<unsigned long long>(w.counts().bytes));
  return 0;
}
