// Tests for the LZF codec: round trips, real compression, hand-built streams, corrupt input.
#include "stereonav/io/lzf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using stereonav::io::lzf_compress;
using stereonav::io::lzf_compress_bound;
using stereonav::io::lzf_decompress;

using Bytes = std::vector<std::uint8_t>;

Bytes compress(const Bytes& in) {
  Bytes out(lzf_compress_bound(in.size()));
  const std::size_t n = lzf_compress(in.data(), in.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

// Decompresses and checks the exact size came back.
Bytes decompress(const Bytes& in, std::size_t expected) {
  Bytes out(expected);
  const std::size_t n = lzf_decompress(in.data(), in.size(), out.data(), out.size());
  EXPECT_EQ(n, expected);
  out.resize(n);
  return out;
}

Bytes random_bytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  Bytes b(n);
  for (auto& v : b) v = static_cast<std::uint8_t>(rng());
  return b;
}

TEST(Lzf, RandomDataRoundTripsWithinTheBound) {
  for (std::size_t n : {1u, 2u, 3u, 31u, 32u, 33u, 1000u, 100000u}) {
    const Bytes in = random_bytes(n, static_cast<std::uint32_t>(n));
    const Bytes c = compress(in);
    ASSERT_GT(c.size(), 0u) << n;
    EXPECT_LE(c.size(), lzf_compress_bound(n)) << n;
    EXPECT_EQ(decompress(c, n), in) << n;
  }
}

TEST(Lzf, RepetitiveDataCompressesWellAndRoundTrips) {
  Bytes in(200000, 0);  // long runs use overlapping references
  const Bytes c = compress(in);
  // Each 3-byte reference covers at most 264 bytes.
  EXPECT_LT(c.size(), in.size() / 80);
  EXPECT_EQ(decompress(c, in.size()), in);

  Bytes text;
  const char* phrase = "the quick brown fox jumps over the lazy dog; ";
  while (text.size() < 50000) text.insert(text.end(), phrase, phrase + std::strlen(phrase));
  const Bytes ct = compress(text);
  EXPECT_LT(ct.size(), text.size() / 10);
  EXPECT_EQ(decompress(ct, text.size()), text);
}

TEST(Lzf, FloatCloudLikeDataRoundTrips) {
  // Smoothly varying floats with NaN holes, like a depth image's z field.
  std::vector<float> z(50000);
  for (std::size_t i = 0; i < z.size(); ++i) {
    z[i] = (i % 97 < 10) ? std::numeric_limits<float>::quiet_NaN() : 1.0f + 0.001f * static_cast<float>(i % 640);
  }
  Bytes in(z.size() * 4);
  std::memcpy(in.data(), z.data(), in.size());
  const Bytes c = compress(in);
  EXPECT_LT(c.size(), in.size());
  EXPECT_EQ(decompress(c, in.size()), in);
}

TEST(Lzf, MixedRandomAndRepeatedBlocksRoundTrip) {
  // Repeats at distances near the 8 KiB window edge exercise the offset limit.
  std::mt19937 rng(7);
  Bytes in;
  const Bytes block = random_bytes(300, 1);
  while (in.size() < 300000) {
    const std::size_t gap = 7000 + rng() % 2000;
    const Bytes noise = random_bytes(gap, static_cast<std::uint32_t>(in.size()));
    in.insert(in.end(), noise.begin(), noise.end());
    in.insert(in.end(), block.begin(), block.end());
  }
  const Bytes c = compress(in);
  EXPECT_EQ(decompress(c, in.size()), in);
}

TEST(Lzf, PeriodicDataOfEveryShortPeriodRoundTrips) {
  // Short periods make overlapping references (back < length), which the decoder widens into
  // chunked copies when it has room and copies byte by byte near the end of the output.
  for (std::size_t period = 1; period <= 40; ++period) {
    const Bytes pattern = random_bytes(period, static_cast<std::uint32_t>(100 + period));
    Bytes in;
    while (in.size() < 5000 + period * 7) in.push_back(pattern[in.size() % period]);
    const Bytes c = compress(in);
    EXPECT_EQ(decompress(c, in.size()), in) << period;  // exact capacity
    Bytes roomy(in.size() + 100);
    ASSERT_EQ(lzf_decompress(c.data(), c.size(), roomy.data(), roomy.size()), in.size()) << period;
    EXPECT_TRUE(std::equal(in.begin(), in.end(), roomy.begin())) << period;
  }
}

TEST(Lzf, CompressReturnsZeroWhenOutputDoesNotFit) {
  const Bytes in = random_bytes(1000, 3);
  Bytes out(500);
  EXPECT_EQ(lzf_compress(in.data(), in.size(), out.data(), out.size()), 0u);
  EXPECT_EQ(lzf_compress(in.data(), 0, out.data(), out.size()), 0u);
}

TEST(Lzf, CompressNeverWritesPastCapacityForAnyCapacity) {
  // Sweeping every capacity below the needed one must give 0 and leave the guard bytes alone.
  const Bytes in = random_bytes(200, 5);
  const std::size_t need = compress(in).size();
  for (std::size_t cap = 0; cap < need; ++cap) {
    Bytes out(cap + 16, 0xAB);
    EXPECT_EQ(lzf_compress(in.data(), in.size(), out.data(), cap), 0u) << cap;
    for (std::size_t i = cap; i < out.size(); ++i) ASSERT_EQ(out[i], 0xAB) << cap;
  }
}

TEST(Lzf, DecodesHandBuiltLiteralAndReferenceTokens) {
  // "abc" as a literal run (ctrl 2 = 3 bytes), then a reference of length 5 (field 3) at offset 3
  // (encoded 2): copies "abcab", overlapping its own output.
  const Bytes stream = {0x02, 'a', 'b', 'c', (3u << 5) | 0x00, 0x02};
  Bytes out(8);
  ASSERT_EQ(lzf_decompress(stream.data(), stream.size(), out.data(), out.size()), 8u);
  EXPECT_EQ(std::string(out.begin(), out.end()), "abcabcab");
}

TEST(Lzf, DecodesLongReferenceWithExtraLengthByte) {
  // Literal 'x', then length field 7 + extra byte 10 -> 7 + 10 + 2 = 19 bytes at offset 1.
  const Bytes stream = {0x00, 'x', (7u << 5) | 0x00, 10, 0x00};
  Bytes out(20);
  ASSERT_EQ(lzf_decompress(stream.data(), stream.size(), out.data(), out.size()), 20u);
  EXPECT_EQ(out, Bytes(20, 'x'));
}

TEST(Lzf, DecompressRejectsReferenceBeforeStartOfOutput) {
  const Bytes stream = {0x00, 'a', (1u << 5) | 0x00, 0x05};  // offset 6 with 1 byte written
  Bytes out(16);
  EXPECT_EQ(lzf_decompress(stream.data(), stream.size(), out.data(), out.size()), 0u);
  const Bytes first = {(1u << 5), 0x00};  // a reference as the very first token
  EXPECT_EQ(lzf_decompress(first.data(), first.size(), out.data(), out.size()), 0u);
}

TEST(Lzf, DecompressRejectsTruncatedTokens) {
  Bytes out(64);
  const Bytes short_literal = {0x05, 'a', 'b'};  // promises 6 bytes, has 2
  EXPECT_EQ(lzf_decompress(short_literal.data(), short_literal.size(), out.data(), out.size()), 0u);
  const Bytes no_offset = {0x00, 'a', (1u << 5)};  // reference without its offset byte
  EXPECT_EQ(lzf_decompress(no_offset.data(), no_offset.size(), out.data(), out.size()), 0u);
  const Bytes no_length = {0x00, 'a', (7u << 5)};  // long reference without its length byte
  EXPECT_EQ(lzf_decompress(no_length.data(), no_length.size(), out.data(), out.size()), 0u);
}

TEST(Lzf, DecompressRejectsOutputOverflowWithoutWritingPastCapacity) {
  const Bytes in = random_bytes(100, 9);
  const Bytes c = compress(in);
  for (std::size_t cap = 0; cap < in.size(); ++cap) {
    Bytes out(cap + 16, 0xCD);
    EXPECT_EQ(lzf_decompress(c.data(), c.size(), out.data(), cap), 0u) << cap;
    for (std::size_t i = cap; i < out.size(); ++i) ASSERT_EQ(out[i], 0xCD) << cap;
  }
}

TEST(Lzf, DecompressOfRandomGarbageNeverCrashes) {
  // Either a clean 0 or some bytes within capacity; the sanitizer build catches any stray access.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    const Bytes junk = random_bytes(1 + rng() % 300, static_cast<std::uint32_t>(trial));
    Bytes out(1 + rng() % 1000);
    const std::size_t n = lzf_decompress(junk.data(), junk.size(), out.data(), out.size());
    EXPECT_LE(n, out.size());
  }
}

TEST(Lzf, DecompressOfFlippedBytesInValidStreamNeverCrashes) {
  const Bytes in = random_bytes(2000, 13);
  Bytes text(5000);
  for (std::size_t i = 0; i < text.size(); ++i) {
    text[i] = static_cast<std::uint8_t>("abcdefg"[i % 7] + in[i % 2000] % 3);  // compressible, not trivial
  }
  const Bytes c = compress(text);
  std::mt19937 rng(17);
  for (int trial = 0; trial < 1000; ++trial) {
    Bytes bad = c;
    bad[rng() % bad.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    Bytes out(text.size());
    EXPECT_LE(lzf_decompress(bad.data(), bad.size(), out.data(), out.size()), out.size());
  }
}

TEST(Lzf, DecompressOfEmptyOrNullInputIsZero) {
  Bytes out(4);
  EXPECT_EQ(lzf_decompress(nullptr, 0, out.data(), out.size()), 0u);
  const Bytes one = {0x00, 'q'};
  EXPECT_EQ(lzf_decompress(one.data(), one.size(), nullptr, 0), 0u);
}

}  // namespace
