// The MCAP reader (what `stereonav replay` reads recordings with) on files our writer made: every
// message back with its channel, times and bytes, zstd-compressed and stored chunks alike; the
// channels' topics and schema names; metadata records; and damaged files (cut short, a corrupt
// chunk, no magic) as McapReadError, never a crash. (The writer's side is checked against the
// specification in test_mcap_writer.cpp and by @mcap/core in mcap_reader_test.mjs.)
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "stereonav/io/mcap_reader.h"
#include "stereonav/io/mcap_writer.h"

namespace stereonav::io {
namespace {

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "/stereonav_mcap_reader_" + name + ".mcap"; }

std::vector<std::uint8_t> slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Two channels, `n` messages alternating between them, small chunks so that there are many.
std::string write_sample(const std::string& name, McapCompression c, int n) {
  McapLimits lim;
  lim.compression = c;
  lim.chunk_bytes = 4096;
  McapWriter w;
  const std::string p = temp_path(name);
  EXPECT_TRUE(w.open(p, "", lim));
  const std::uint16_t s = w.add_schema("stereonav.Sample", "jsonschema", "{}");
  EXPECT_EQ(w.add_channel(s, "/a", "json"), 1);
  EXPECT_EQ(w.add_channel(s, "/b", "json"), 2);
  EXPECT_TRUE(w.add_metadata("setup", {{"board", "sim"}, {"empty", ""}, {"text", std::string(5000, 'x')}}));
  for (int i = 0; i < n; ++i) {
    const std::string body = "{\"i\":" + std::to_string(i) + "}";
    EXPECT_TRUE(w.write(static_cast<std::uint16_t>(1 + i % 2), 1000u + static_cast<std::uint64_t>(i), 7u, body.data(), body.size()));
  }
  EXPECT_TRUE(w.close());
  return p;
}

void expect_sample(const McapReader& r, int n) {
  ASSERT_EQ(r.messages().size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const McapReader::Message& m = r.messages()[static_cast<std::size_t>(i)];
    EXPECT_EQ(m.channel, 1 + i % 2);
    EXPECT_EQ(m.log_time_ns, 1000u + static_cast<std::uint64_t>(i));
    EXPECT_EQ(m.publish_time_ns, 7u);
    EXPECT_EQ(std::string(reinterpret_cast<const char*>(m.data), m.size), "{\"i\":" + std::to_string(i) + "}");
  }
  ASSERT_NE(r.channel("/b"), nullptr);
  EXPECT_EQ(r.channel("/b")->id, 2);
  EXPECT_EQ(r.channel("/b")->schema_name, "stereonav.Sample");
  EXPECT_EQ(r.channel("/b")->message_encoding, "json");
  EXPECT_EQ(r.channel("/c"), nullptr);
  EXPECT_EQ(r.messages_on("/a").size(), static_cast<std::size_t>((n + 1) / 2));
  const auto* m = r.metadata("setup");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->at("board"), "sim");
  EXPECT_EQ(m->at("empty"), "");
  EXPECT_EQ(m->at("text"), std::string(5000, 'x'));
  EXPECT_EQ(r.metadata("other"), nullptr);
}

TEST(McapReader, ReadsEveryMessageOfZstdChunks) {
  McapReader r;
  r.read_file(write_sample("zstd", McapCompression::kZstd, 2000));
  expect_sample(r, 2000);
}

TEST(McapReader, ReadsEveryMessageOfStoredChunks) {
  McapReader r;
  r.read_file(write_sample("none", McapCompression::kNone, 2000));
  expect_sample(r, 2000);
}

TEST(McapReader, DamagedFilesAreErrorsNotCrashes) {
  const std::vector<std::uint8_t> good = slurp(write_sample("damage", McapCompression::kZstd, 500));
  McapReader r;
  // Every cut: an error (no data end yet), or, once the data section is complete (only the
  // summary lost), every message; never a crash or a silent partial read.
  std::size_t refused = 0;
  for (std::size_t cut = 0; cut + 1 < good.size(); cut += 97) {
    try {
      r.read_bytes(good.data(), cut);
      EXPECT_EQ(r.messages().size(), 500u) << "cut at " << cut;
    } catch (const McapReadError&) {
      ++refused;
      EXPECT_LT(cut, good.size() - 20) << "a complete file refused";
    }
  }
  EXPECT_GT(refused, good.size() / 97 / 2);
  // Flipped bytes anywhere: either read (a changed payload) or an error; never a crash.
  for (std::size_t at = 8; at < good.size(); at += 61) {
    std::vector<std::uint8_t> bad = good;
    bad[at] ^= 0x5a;
    try {
      r.read_bytes(bad.data(), bad.size());
    } catch (const McapReadError&) {
    }
  }
  EXPECT_THROW(r.read_file(temp_path("absent")), McapReadError);
  const std::uint8_t text[] = "not an mcap file";
  EXPECT_THROW(r.read_bytes(text, sizeof text), McapReadError);
}

}  // namespace
}  // namespace stereonav::io
