// stereonav's block matcher: exact integer shifts, sub-pixel shifts, no-match rules, the two-thread
// split giving the same result as one thread, refusals, and no allocation per frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/stereo/block_matcher.h"

namespace stereonav::stereo {
namespace {

constexpr int kW = 331, kH = 123;  // awkward sizes

std::uint8_t noise(int x, int y) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 0x8DA6B343u ^ static_cast<std::uint32_t>(y) * 0xD8163841u;
  h ^= h >> 13;
  h *= 0x7FEB352Du;
  h ^= h >> 16;
  return static_cast<std::uint8_t>(h >> 24);
}

// A right view that is the left one shifted by `d` pixels (left x sees right x - d).
void shifted_pair(int d, std::vector<std::uint8_t>& left, std::vector<std::uint8_t>& right) {
  left.resize(kW * kH);
  right.resize(kW * kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      left[y * kW + x] = noise(x, y);
      right[y * kW + x] = noise(x + d, y);
    }
}

std::vector<std::int16_t> match(const BlockMatcherConfig& c, const std::vector<std::uint8_t>& l,
                                const std::vector<std::uint8_t>& r) {
  BlockMatcher m;
  m.init(c, kW, kH);
  std::vector<std::int16_t> out(kW * kH, 1234);
  m.compute(l.data(), kW, r.data(), kW, out.data(), kW);
  return out;
}

TEST(BlockMatcher, FindsAnIntegerShiftEverywhereInsideTheSearchArea) {
  std::vector<std::uint8_t> l, r;
  shifted_pair(9, l, r);
  BlockMatcherConfig c;
  c.num_disparities = 32;
  c.block_size = 9;
  const std::vector<std::int16_t> out = match(c, l, r);
  const int h = c.block_size / 2, x0 = c.num_disparities - 1 + h;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool inside = y >= h && y < kH - h && x >= x0 && x < kW - h;
      if (!inside) {
        ASSERT_EQ(out[y * kW + x], BlockMatcher::kNoMatch) << x << "," << y;
      } else {  // the sub-pixel fit of an asymmetric cost valley may move it by 1/16 px
        ASSERT_NEAR(out[y * kW + x], 9 * 16, 1) << x << "," << y;
      }
    }
  }
}

TEST(BlockMatcher, TwoThreadsGiveExactlyTheOneThreadResult) {
  std::vector<std::uint8_t> l, r;
  shifted_pair(5, l, r);
  for (std::size_t i = 0; i < r.size(); i += 7) r[i] = static_cast<std::uint8_t>(r[i] / 2 + 40);  // imperfect
  BlockMatcherConfig one;
  one.num_disparities = 48;
  one.threads = 1;
  BlockMatcherConfig two = one;
  two.threads = 2;
  EXPECT_EQ(match(one, l, r), match(two, l, r));
}

// A foreground strip at disparity 20 in front of a background at disparity 4: background pixels
// just right of the strip's left edge in the left view are hidden behind it in the right view
// (occluded), so whatever the window picks there is wrong. The left-right check drops those
// matches and only those: it never changes a match, and leaves the unoccluded ones alone.
TEST(BlockMatcher, LeftRightCheckDropsMatchesInTheOccludedBand) {
  constexpr int kFg0 = 140, kFg1 = 230;  // the strip's columns in the right view
  std::vector<std::uint8_t> l(kW * kH), r(kW * kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool fg_r = x >= kFg0 && x < kFg1, fg_l = x - 20 >= kFg0 && x - 20 < kFg1;
      r[y * kW + x] = fg_r ? noise(x + 1000, y) : noise(x, y);
      l[y * kW + x] = fg_l ? noise(x - 20 + 1000, y) : noise(x - 4, y);
    }
  BlockMatcherConfig plain;
  plain.num_disparities = 32;
  plain.block_size = 9;
  BlockMatcherConfig checked = plain;
  checked.disp12_max_diff = 1;
  const std::vector<std::int16_t> a = match(plain, l, r), b = match(checked, l, r);
  int occluded_plain = 0, occluded_checked = 0, clear_plain = 0, clear_checked = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::int16_t pa = a[y * kW + x], pb = b[y * kW + x];
      ASSERT_TRUE(pb == BlockMatcher::kNoMatch || pb == pa) << x << "," << y;
      const bool occluded = x >= kFg0 + 4 && x < kFg0 + 20;  // left background whose x - 4 is hidden
      const bool clear = x >= kFg0 + 20 + 8 && x < kFg1 + 20 - 8;  // well inside the strip
      if (occluded) {
        occluded_plain += pa != BlockMatcher::kNoMatch;
        occluded_checked += pb != BlockMatcher::kNoMatch;
      }
      if (clear) {
        clear_plain += pa != BlockMatcher::kNoMatch;
        clear_checked += pb != BlockMatcher::kNoMatch;
      }
    }
  EXPECT_GT(occluded_plain, 0);
  EXPECT_LT(occluded_checked, occluded_plain / 4);
  EXPECT_EQ(clear_checked, clear_plain);
  EXPECT_GT(clear_plain, 0);
  BlockMatcherConfig two = checked;
  two.threads = 1;
  EXPECT_EQ(match(two, l, r), b);  // one thread or two: the same result with the check too
}

TEST(BlockMatcher, FlatImagesHaveNoTextureAndNoMatch) {
  std::vector<std::uint8_t> flat(kW * kH, 128);
  BlockMatcherConfig c;
  c.num_disparities = 16;
  for (std::int16_t d : match(c, flat, flat)) ASSERT_EQ(d, BlockMatcher::kNoMatch);
}

TEST(BlockMatcher, RepeatedPatternsFailTheUniquenessTest) {
  // A pattern repeating every 8 px along x: disparities 3 and 11 match equally well.
  std::vector<std::uint8_t> l(kW * kH), r(kW * kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      l[y * kW + x] = noise(x % 8, y);
      r[y * kW + x] = noise((x + 3) % 8, y);
    }
  BlockMatcherConfig c;
  c.num_disparities = 32;
  c.block_size = 9;
  for (std::int16_t d : match(c, l, r)) ASSERT_EQ(d, BlockMatcher::kNoMatch);
}

TEST(BlockMatcher, RefusesConfigsItCannotHold) {
  BlockMatcher m;
  BlockMatcherConfig c;
  c.num_disparities = 20;
  EXPECT_THROW(m.init(c, kW, kH), std::invalid_argument);
  c = BlockMatcherConfig{};
  c.block_size = 8;
  EXPECT_THROW(m.init(c, kW, kH), std::invalid_argument);
  c = BlockMatcherConfig{};
  c.block_size = 25;  // 625 * 62 overflows int16 costs
  EXPECT_THROW(m.init(c, kW, kH), std::invalid_argument);
  c = BlockMatcherConfig{};
  c.threads = 3;
  EXPECT_THROW(m.init(c, kW, kH), std::invalid_argument);
  EXPECT_THROW(m.init(BlockMatcherConfig{}, 70, kH), std::invalid_argument);  // narrower than 64 + 15
}

TEST(BlockMatcher, NeverAllocatesPerFrame) {
  std::vector<std::uint8_t> l, r;
  shifted_pair(4, l, r);
  BlockMatcher m;
  m.init(BlockMatcherConfig{}, kW, kH);
  std::vector<std::int16_t> out(kW * kH);
  hal::alloc_guard::ProcessScope guard;  // both threads
  for (int i = 0; i < 5; ++i) m.compute(l.data(), kW, r.data(), kW, out.data(), kW);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::stereo
