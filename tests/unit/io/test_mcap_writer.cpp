// The MCAP writer, read back by a small reader written here from the specification (mcap.dev/spec):
// magic at both ends, the footer's summary offsets and CRC, every chunk found from its chunk index,
// decompressed, its CRC checked and each message found at the offset its message index gives;
// statistics; refusals (an oversized message, a full chunk table, an unwritable path) counted and
// clear; no heap allocation per message, chunk boundaries included. (tests/unit/io/mcap_reader_test.mjs
// reads the same kind of file with the @mcap/core npm package.)
#include <gtest/gtest.h>

#include <zlib.h>
#include <zstd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/io/mcap_writer.h"

namespace stereonav::io {
namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/stereonav_mcap_" + name + ".mcap";
}

std::vector<std::uint8_t> slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct In {
  const std::uint8_t* p;
  const std::uint8_t* end;
  void skip(std::size_t n) {
    if (static_cast<std::size_t>(end - p) < n) throw std::runtime_error("skip past the end");
    p += n;
  }
  std::uint64_t le(int n) {  // n <= 8
    if (end - p < n) throw std::runtime_error("read past the end");
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
    p += n;
    return v;
  }
  std::string str() {
    const std::size_t n = le(4);
    if (static_cast<std::size_t>(end - p) < n) throw std::runtime_error("string past the end");
    std::string s(reinterpret_cast<const char*>(p), n);
    p += n;
    return s;
  }
};

struct Message {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time;
  std::string data;
};

struct Read {
  std::map<std::string, std::uint16_t> channels;  // topic -> id, from the summary
  std::map<std::uint8_t, int> summary_records;    // opcode -> count
  std::vector<Message> messages;                  // through the chunk indexes, in file order
  std::uint64_t stats_messages = 0;
  std::uint32_t stats_chunks = 0;
  int indexed = 0;                                // messages found through a message index
};

// The indexed route a seeking reader takes: footer -> summary -> chunk indexes -> chunks.
Read read_indexed(const std::vector<std::uint8_t>& f) {
  static const std::uint8_t magic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
  Read r;
  if (f.size() < 16 + 29 || !std::equal(magic, magic + 8, f.begin()) || !std::equal(magic, magic + 8, f.end() - 8)) {
    throw std::runtime_error("magic");
  }
  In footer{f.data() + f.size() - 8 - 29, f.data() + f.size() - 8};
  if (footer.le(1) != 0x02 || footer.le(8) != 20) throw std::runtime_error("footer");
  const std::uint64_t summary_start = footer.le(8), offsets_start = footer.le(8);
  const std::uint32_t crc = static_cast<std::uint32_t>(footer.le(4));
  const std::size_t crc_end = f.size() - 8 - 4;
  if (crc != crc32(crc32(0L, Z_NULL, 0), f.data() + summary_start, static_cast<uInt>(crc_end - summary_start))) {
    throw std::runtime_error("summary crc");
  }
  In s{f.data() + summary_start, f.data() + offsets_start};
  while (s.p < s.end) {
    const std::uint8_t op = static_cast<std::uint8_t>(s.le(1));
    const std::uint64_t len = s.le(8);
    In c{s.p, s.p + len};
    s.p += len;
    ++r.summary_records[op];
    if (op == 0x04) {
      const std::uint16_t id = static_cast<std::uint16_t>(c.le(2));
      c.le(2);
      r.channels[c.str()] = id;
    } else if (op == 0x0B) {
      r.stats_messages = c.le(8);
      c.skip(2 + 4 + 4 + 4);
      r.stats_chunks = static_cast<std::uint32_t>(c.le(4));
    } else if (op == 0x08) {
      c.skip(16);
      const std::uint64_t start = c.le(8), length = c.le(8);
      std::map<std::uint16_t, std::uint64_t> mi;
      const std::uint64_t map_len = c.le(4);
      for (std::uint64_t k = 0; k < map_len; k += 10) {
        const std::uint16_t ch = static_cast<std::uint16_t>(c.le(2));
        mi[ch] = c.le(8);
      }
      c.le(8);
      const std::string compression = c.str();
      // The chunk itself.
      In k{f.data() + start, f.data() + start + length};
      if (k.le(1) != 0x06 || k.le(8) != length - 9) throw std::runtime_error("chunk record");
      k.skip(16);
      const std::uint64_t raw_size = k.le(8);
      const std::uint32_t raw_crc = static_cast<std::uint32_t>(k.le(4));
      if (k.str() != compression) throw std::runtime_error("chunk compression");
      const std::uint64_t body = k.le(8);
      std::vector<std::uint8_t> raw(raw_size);
      if (compression == "zstd") {
        if (ZSTD_decompress(raw.data(), raw.size(), k.p, body) != raw_size) throw std::runtime_error("zstd");
      } else {
        std::copy(k.p, k.p + body, raw.begin());
      }
      if (raw_crc != crc32(crc32(0L, Z_NULL, 0), raw.data(), static_cast<uInt>(raw.size()))) {
        throw std::runtime_error("chunk crc");
      }
      std::map<std::uint64_t, Message> at;  // by offset in the chunk
      for (In m{raw.data(), raw.data() + raw.size()}; m.p < m.end;) {
        const std::uint64_t off = static_cast<std::uint64_t>(m.p - raw.data());
        const std::uint8_t rop = static_cast<std::uint8_t>(m.le(1));
        const std::uint64_t rlen = m.le(8);
        In b{m.p, m.p + rlen};
        m.p += rlen;
        if (rop != 0x05) continue;
        Message msg;
        msg.channel = static_cast<std::uint16_t>(b.le(2));
        msg.sequence = static_cast<std::uint32_t>(b.le(4));
        msg.log_time = b.le(8);
        b.le(8);
        msg.data.assign(reinterpret_cast<const char*>(b.p), static_cast<std::size_t>(b.end - b.p));
        at[off] = msg;
        r.messages.push_back(msg);
      }
      // Each channel's message index: every entry points at one of its messages, with its time.
      for (const auto& [ch, off] : mi) {
        In x{f.data() + off, f.data() + f.size()};
        if (x.le(1) != 0x07) throw std::runtime_error("message index record");
        x.le(8);
        if (x.le(2) != ch) throw std::runtime_error("message index channel");
        const std::uint64_t n = x.le(4) / 16;
        for (std::uint64_t e = 0; e < n; ++e) {
          const std::uint64_t t = x.le(8), o = x.le(8);
          const auto it = at.find(o);
          if (it == at.end() || it->second.channel != ch || it->second.log_time != t) {
            throw std::runtime_error("message index entry");
          }
          ++r.indexed;
        }
      }
    }
  }
  return r;
}

McapLimits small(McapCompression c) {
  McapLimits l;
  l.chunk_bytes = 8192;  // several chunks from a few dozen messages
  l.max_chunks = 64;
  l.max_channels = 4;
  l.compression = c;
  return l;
}

TEST(McapWriter, IndexedReadGivesEveryMessageOfEveryChannelInOrder) {
  for (McapCompression c : {McapCompression::kZstd, McapCompression::kNone}) {
    const std::string path = temp_path(c == McapCompression::kZstd ? "zstd" : "none");
    McapWriter w;
    ASSERT_TRUE(w.open(path, "", small(c))) << w.error();
    const std::uint16_t schema = w.add_schema("stereonav.Test", "jsonschema", R"({"type":"object"})");
    const std::uint16_t a = w.add_channel(schema, "/a", "json");
    const std::uint16_t b = w.add_channel(schema, "/b", "json");
    ASSERT_EQ(schema, 1);
    ASSERT_EQ(a, 1);
    ASSERT_EQ(b, 2);
    for (int i = 0; i < 60; ++i) {
      const std::string m = "{\"i\":" + std::to_string(i) + ",\"pad\":\"" + std::string(static_cast<std::size_t>(i * 17 % 900), 'x') + "\"}";
      ASSERT_TRUE(w.write(i % 3 == 0 ? b : a, 1000u + static_cast<std::uint64_t>(i), 1000u + static_cast<std::uint64_t>(i),
                          m.data(), m.size()));
    }
    ASSERT_TRUE(w.close()) << w.error();
    EXPECT_GT(w.counts().chunks, 3u);
    const Read r = read_indexed(slurp(path));
    EXPECT_EQ(r.channels.at("/a"), a);
    EXPECT_EQ(r.channels.at("/b"), b);
    EXPECT_EQ(r.summary_records.at(0x03), 1);
    EXPECT_EQ(r.summary_records.at(0x0B), 1);
    EXPECT_EQ(r.summary_records.at(0x08), static_cast<int>(w.counts().chunks));
    EXPECT_EQ(r.stats_messages, 60u);
    EXPECT_EQ(r.stats_chunks, w.counts().chunks);
    ASSERT_EQ(r.messages.size(), 60u);
    EXPECT_EQ(r.indexed, 60);
    std::uint32_t seq[3] = {0, 0, 0};
    for (int i = 0; i < 60; ++i) {
      const Message& m = r.messages[static_cast<std::size_t>(i)];
      EXPECT_EQ(m.log_time, 1000u + static_cast<std::uint64_t>(i));
      EXPECT_EQ(m.channel, i % 3 == 0 ? b : a);
      EXPECT_EQ(m.sequence, seq[m.channel]++);
      EXPECT_EQ(m.data.rfind("{\"i\":" + std::to_string(i) + ",", 0), 0u);
    }
    EXPECT_EQ(static_cast<std::uint64_t>(slurp(path).size()), w.counts().bytes);
    std::remove(path.c_str());
  }
}

TEST(McapWriter, RefusalsAreCountedAndTheFileStaysReadable) {
  const std::string path = temp_path("refusals");
  McapWriter w;
  McapLimits l = small(McapCompression::kZstd);
  l.max_chunks = 2;
  ASSERT_TRUE(w.open(path, "", l));
  const std::uint16_t ch = w.add_channel(0, "/raw", "application/octet-stream");
  ASSERT_EQ(ch, 1);
  const std::vector<char> big(l.chunk_bytes, 'b'), part(3000, 'p');
  EXPECT_FALSE(w.write(ch, 1, 1, big.data(), big.size()));  // larger than a chunk
  EXPECT_FALSE(w.write(7, 1, 1, part.data(), part.size()));  // no such channel
  EXPECT_TRUE(w.error().empty());                            // neither stops the recording
  int written = 0;
  for (int i = 0; i < 20; ++i) written += w.write(ch, 10u + static_cast<std::uint64_t>(i), 0, part.data(), part.size()) ? 1 : 0;
  EXPECT_NE(w.error().find("2 chunks"), std::string::npos) << w.error();
  EXPECT_EQ(w.counts().refused, 2u + static_cast<std::uint64_t>(20 - written));
  EXPECT_EQ(w.counts().messages, static_cast<std::uint64_t>(written));
  w.close();
  // The chunks that fit are complete; the table being full is the only loss.
  const Read r = read_indexed(slurp(path));
  EXPECT_EQ(r.stats_chunks, 2u);
  std::remove(path.c_str());
}

TEST(McapWriter, AnUnwritablePathIsAClearErrorAtOpen) {
  McapWriter w;
  EXPECT_FALSE(w.open("/nonexistent-dir/x.mcap", ""));
  EXPECT_NE(w.error().find("/nonexistent-dir/x.mcap"), std::string::npos) << w.error();
  EXPECT_FALSE(w.is_open());
  EXPECT_EQ(w.add_channel(0, "/x", "json"), 0);
}

TEST(McapWriter, WritingMessagesAndChunksAllocatesNothing) {
  const std::string path = temp_path("alloc");
  McapWriter w;
  ASSERT_TRUE(w.open(path, "", small(McapCompression::kZstd)));
  const std::uint16_t ch = w.add_channel(0, "/raw", "application/octet-stream");
  const std::vector<char> part(1500, 'q');
  std::uint64_t chunks_before = 0, allocations = 0;
  {
    hal::alloc_guard::ProcessScope guard;
    for (int i = 0; i < 40; ++i) ASSERT_TRUE(w.write(ch, static_cast<std::uint64_t>(i), 0, part.data(), part.size()));
    allocations = guard.allocations();
    chunks_before = w.counts().chunks;
  }
  EXPECT_GE(chunks_before, 5u);  // chunk boundaries (compression, message indexes) were crossed
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(w.close());
  std::remove(path.c_str());
}

}  // namespace
}  // namespace stereonav::io
