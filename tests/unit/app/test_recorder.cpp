// The run's recorder: what the loop posts comes out in the MCAP file in order; a full ring drops
// and counts instead of waiting; an encoder that cannot fit its output is a counted drop; posting
// and the writer thread allocate nothing; an unwritable path is a clear error at open.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "out/recorder.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::app {
namespace {

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "/stereonav_recorder_" + name + ".mcap"; }

std::vector<std::uint8_t> slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// {"n": <the posted int>}: the raw bytes are one int32.
std::size_t encode_int(const std::uint8_t* raw, std::size_t size, std::uint64_t, char* out, std::size_t cap) {
  std::int32_t v = 0;
  if (size != sizeof v) return 0;
  std::memcpy(&v, raw, sizeof v);
  const int n = std::snprintf(out, cap, "{\"n\":%d}", v);
  return n > 0 && static_cast<std::size_t>(n) < cap ? static_cast<std::size_t>(n) : 0;
}
std::size_t encode_nothing(const std::uint8_t*, std::size_t, std::uint64_t, char*, std::size_t) { return 0; }

// The JSON bodies of the file's messages, in file order (chunks stored: no compression to undo).
std::vector<std::string> bodies(const std::vector<std::uint8_t>& f) {
  std::vector<std::string> out;
  const std::string s(f.begin(), f.end());
  for (std::size_t at = s.find("{\"n\":"); at != std::string::npos; at = s.find("{\"n\":", at + 1)) {
    out.push_back(s.substr(at, s.find('}', at) - at + 1));
  }
  return out;
}

RecorderLimits stored(std::size_t ring) {
  RecorderLimits l;
  l.ring_bytes = ring;
  l.encoded_bytes = 4096;
  l.mcap.chunk_bytes = 8192;
  l.mcap.compression = io::McapCompression::kNone;
  return l;
}

TEST(Recorder, EveryPostedMessageIsInTheFileInOrder) {
  const std::string path = temp_path("order");
  Recorder r;
  ASSERT_TRUE(r.open(path, stored(1 << 20))) << r.error();
  const int t = r.add_topic("/n", "stereonav.N", R"({"type":"object"})", encode_int);
  ASSERT_EQ(t, 0);
  ASSERT_TRUE(r.start());
  for (std::int32_t i = 0; i < 2000; ++i) ASSERT_TRUE(r.post(t, 1000u + static_cast<std::uint64_t>(i), &i, sizeof i));
  r.stop();
  EXPECT_EQ(r.counts().messages, 2000u);
  EXPECT_EQ(r.counts().dropped, 0u);
  const std::vector<std::uint8_t> f = slurp(path);
  EXPECT_EQ(f.size(), r.counts().bytes);
  const std::vector<std::string> b = bodies(f);
  ASSERT_EQ(b.size(), 2000u);
  for (int i = 0; i < 2000; ++i) ASSERT_EQ(b[static_cast<std::size_t>(i)], "{\"n\":" + std::to_string(i) + "}");
  std::remove(path.c_str());
}

TEST(Recorder, AFullRingDropsAndCountsInsteadOfWaiting) {
  const std::string path = temp_path("full");
  Recorder r;
  ASSERT_TRUE(r.open(path, stored(4096)));
  const int t = r.add_topic("/n", "", "", encode_int);
  // No writer yet: nothing drains, so the ring fills (32 bytes an entry) and then refuses.
  int accepted = 0;
  for (std::int32_t i = 0; i < 200; ++i) accepted += r.post(t, 1, &i, sizeof i) ? 1 : 0;
  EXPECT_EQ(accepted, 4096 / 32);
  EXPECT_EQ(r.counts().dropped, static_cast<std::uint64_t>(200 - accepted));
  std::vector<std::uint8_t> big(2048, 0);  // more than a quarter of the ring: never accepted
  EXPECT_EQ(r.reserve(t, big.size(), 1), nullptr);
  ASSERT_TRUE(r.start());
  r.stop();  // the writer drains what was accepted
  EXPECT_EQ(r.counts().messages, static_cast<std::uint64_t>(accepted));
  EXPECT_EQ(bodies(slurp(path)).size(), static_cast<std::size_t>(accepted));
  std::remove(path.c_str());
}

TEST(Recorder, TheRingWrapsAroundWithoutLosingOrder) {
  const std::string path = temp_path("wrap");
  Recorder r;
  ASSERT_TRUE(r.open(path, stored(4096)));
  const int t = r.add_topic("/n", "", "", encode_int);
  const int pad = r.add_topic("/pad", "", "", encode_nothing);  // odd-sized entries move the wrap point
  ASSERT_TRUE(r.start());
  std::vector<std::uint8_t> filler(37, 1);
  std::int32_t sent = 0;
  for (int round = 0; round < 3000; ++round) {
    if (r.post(t, 1, &sent, sizeof sent)) ++sent;
    r.post(pad, 1, filler.data(), filler.size());
  }
  r.stop();
  const std::vector<std::string> b = bodies(slurp(path));
  ASSERT_EQ(b.size(), static_cast<std::size_t>(sent));
  for (int i = 0; i < sent; ++i) ASSERT_EQ(b[static_cast<std::size_t>(i)], "{\"n\":" + std::to_string(i) + "}");
  EXPECT_GE(r.counts().dropped, 3000u);  // every /pad message: its encoder gives nothing
}

TEST(Recorder, PostingAndWritingAllocateNothing) {
  const std::string path = temp_path("alloc");
  Recorder r;
  RecorderLimits l = stored(1 << 16);
  l.mcap.compression = io::McapCompression::kZstd;
  ASSERT_TRUE(r.open(path, l));
  const int t = r.add_topic("/n", "stereonav.N", "{}", encode_int);
  ASSERT_TRUE(r.start());
  std::uint64_t allocations = 0;
  {
    hal::alloc_guard::ProcessScope guard;  // the writer thread too: it encodes and writes meanwhile
    for (std::int32_t i = 0; i < 20000; ++i) r.post(t, static_cast<std::uint64_t>(i), &i, sizeof i);
    while (r.counts().messages + r.counts().dropped < 20000) std::this_thread::yield();
    allocations = guard.allocations();
  }
  r.stop();
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(r.counts().messages, 0u);
  std::remove(path.c_str());
}

TEST(Recorder, AnUnwritablePathIsAClearErrorAtOpen) {
  Recorder r;
  EXPECT_FALSE(r.open("/nonexistent-dir/run.mcap"));
  EXPECT_NE(r.error().find("/nonexistent-dir/run.mcap"), std::string::npos) << r.error();
  EXPECT_EQ(r.add_topic("/n", "", "", encode_int), -1);
  int x = 0;
  EXPECT_FALSE(r.post(0, 0, &x, sizeof x));
}

}  // namespace
}  // namespace stereonav::app
