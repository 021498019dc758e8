// stereonav's semi-global matcher: exact shifts on noise, the SIMD kernels bit-identical to the
// scalar reference (awkward sizes, odd disparity counts, strides), any thread count giving the
// one-thread result, no allocation per frame (first frame included), refusals naming the numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/stereo/sgm_matcher.h"

namespace stereonav::stereo {
namespace {

std::uint8_t noise(int x, int y) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 0x8DA6B343u ^ static_cast<std::uint32_t>(y) * 0xD8163841u;
  h ^= h >> 13;
  h *= 0x7FEB352Du;
  h ^= h >> 16;
  return static_cast<std::uint8_t>(h >> 24);
}

// A pair with rows `stride` bytes apart: textured background at disparity `bg`, a rectangle at
// `fg` in front, plus a smooth ramp and some per-pixel noise in the right view (imperfect match).
struct Pair {
  int w, h;
  std::size_t stride;
  std::vector<std::uint8_t> left, right;
};

Pair make_pair(int w, int h, std::size_t stride, int bg, int fg) {
  Pair p{w, h, stride, std::vector<std::uint8_t>(stride * h, 7), std::vector<std::uint8_t>(stride * h, 7)};
  auto texture = [&](int x, int y) { return static_cast<std::uint8_t>((noise(x / 2, y / 2) / 2 + x / 8 + 40) & 0xFF); };
  auto in_fg = [&](int x, int y) { return x > w / 3 && x < 2 * w / 3 && y > h / 4 && y < 3 * h / 4; };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      p.left[y * stride + x] = texture(x, y);
      // Right pixel xr shows the left pixel xr + d of whichever surface is in front there.
      const bool fg_here = in_fg(x + fg, y);
      const int xs = x + (fg_here ? fg : bg);
      const int v = texture(xs, y) + (noise(x + 1000, y) % 5) - 2;
      p.right[y * stride + x] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
    }
  }
  return p;
}

std::vector<std::int16_t> run(const SgmConfig& c, const Pair& p) {
  SgmMatcher m;
  m.init(c, p.w, p.h);
  const std::size_t out_stride = static_cast<std::size_t>(p.w) + 3;
  std::vector<std::int16_t> out(out_stride * p.h, 1234);
  m.compute(p.left.data(), p.stride, p.right.data(), p.stride, out.data(), out_stride);
  return out;
}

TEST(SgmMatcher, FindsAnIntegerShiftOnNoiseToASixteenthOfAPixel) {
  const int w = 200, h = 90, d = 9;
  Pair p{w, h, static_cast<std::size_t>(w), std::vector<std::uint8_t>(w * h), std::vector<std::uint8_t>(w * h)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      p.left[y * w + x] = noise(x, y);
      p.right[y * w + x] = noise(x + d, y);
    }
  SgmConfig c;
  c.num_disparities = 32;
  c.threads = 1;
  const std::vector<std::int16_t> out = run(c, p);
  const std::size_t os = static_cast<std::size_t>(w) + 3;
  int exact = 0, inside = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::int16_t v = out[y * os + x];
      if (x <= d) {  // d = x is the end of the range there: refused
        EXPECT_NE(v, 9 * 16) << "left pixels without a right pixel cannot match at d " << x << "," << y;
        continue;
      }
      if (x >= w - 4) continue;  // the right view repeats its edge there
      ++inside;
      exact += std::abs(v - 9 * 16) <= 1 ? 1 : 0;  // an asymmetric cost valley moves the fit by 1/16 px
    }
  }
  EXPECT_GT(exact, inside * 99 / 100) << exact << " of " << inside;
}

TEST(SgmMatcher, FindsTheForegroundAndTheBackground) {
  const Pair p = make_pair(240, 120, 240, 6, 21);
  SgmConfig c;
  c.num_disparities = 48;
  const std::vector<std::int16_t> out = run(c, p);
  const std::size_t os = 243;
  int good = 0, valid = 0, n = 0;
  for (int y = 10; y < 110; ++y) {
    for (int x = 40; x < 236; ++x) {
      const bool fg = x > 80 && x < 160 && y > 30 && y < 90;
      const bool edge = std::abs(x - 80) < 25 || std::abs(x - 160) < 25 || std::abs(y - 30) < 4 || std::abs(y - 90) < 4;
      if (edge) continue;
      ++n;
      const std::int16_t v = out[y * os + x];
      if (v == SgmMatcher::kNoMatch) continue;
      ++valid;
      good += std::abs(v - (fg ? 21 : 6) * 16) <= 16 ? 1 : 0;
    }
  }
  EXPECT_GT(valid, n * 95 / 100);
  EXPECT_GT(good, valid * 99 / 100);
}

// Every SIMD version this machine can run gives the scalar reference's output, bit for bit.
TEST(SgmMatcher, SimdKernelsAreBitIdenticalToTheScalarReference) {
  struct Case {
    int w, h;
    std::size_t stride;
    int nd, paths;
    SgmCensus census;
  };
  const Case cases[] = {{631, 479, 640, 64, 4, SgmCensus::k5x5},
                        {631, 479, 631, 37, 8, SgmCensus::kCs9x7},
                        {631, 479, 640, 64, 5, SgmCensus::k5x5},
                        {97, 41, 101, 19, 4, SgmCensus::kCs9x7},
                        {97, 41, 101, 19, 5, SgmCensus::kCs9x7},
                        {120, 33, 123, 96, 8, SgmCensus::k5x5}};
  int compared = 0;
  for (const Case& k : cases) {
    const Pair p = make_pair(k.w, k.h, k.stride, 3, std::min(k.nd - 3, 30));
    SgmConfig c;
    c.num_disparities = k.nd;
    c.paths = k.paths;
    c.census = k.census;
    c.threads = 2;
    c.simd = SgmSimd::kScalar;
    const std::vector<std::int16_t> reference = run(c, p);
    for (SgmSimd s : {SgmSimd::kSse2, SgmSimd::kAvx2, SgmSimd::kAvx512, SgmSimd::kNeon}) {
      if (!sgm_simd_available(s)) continue;
      c.simd = s;
      EXPECT_EQ(run(c, p), reference) << to_string(s) << " " << k.w << "x" << k.h << " nd " << k.nd << " paths "
                                      << k.paths;
      ++compared;
    }
  }
#if defined(__x86_64__) || defined(__aarch64__)
  EXPECT_GT(compared, 0) << "no SIMD version was compared";
#endif
}

TEST(SgmMatcher, AnyThreadCountGivesTheOneThreadResult) {
  const Pair p = make_pair(331, 123, 333, 4, 17);
  for (int paths : {4, 5, 8}) {
    SgmConfig one;
    one.num_disparities = 40;
    one.paths = paths;
    one.census = paths == 8 ? SgmCensus::kCs9x7 : SgmCensus::k5x5;
    one.threads = 1;
    SgmConfig three = one;
    three.threads = 3;
    EXPECT_EQ(run(one, p), run(three, p)) << paths << " paths";
  }
}

TEST(SgmMatcher, NeverAllocatesPerFrame) {
  const Pair p = make_pair(320, 200, 320, 5, 20);
  for (int paths : {4, 5, 8}) {
    SgmConfig c;
    c.paths = paths;
    c.threads = 3;
    SgmMatcher m;
    m.init(c, p.w, p.h);
    std::vector<std::int16_t> out(static_cast<std::size_t>(p.w) * p.h);
    hal::alloc_guard::ProcessScope guard;  // the workers too, the first frame included
    for (int frame = 0; frame < 3; ++frame) {
      m.compute(p.left.data(), p.stride, p.right.data(), p.stride, out.data(), static_cast<std::size_t>(p.w));
    }
    EXPECT_EQ(guard.allocations(), 0u) << paths << " paths";
  }
}

TEST(SgmMatcher, RefusesWhatCannotFitNamingTheNumbers) {
  SgmConfig c;
  c.num_disparities = 128;
  c.max_bytes = std::size_t{64} << 20;
  SgmMatcher m;
  try {
    m.init(c, 1280, 720);
    FAIL() << "1280x720x128 in 64 MiB accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("1280x720"), std::string::npos) << what;
    EXPECT_NE(what.find("128 disparities"), std::string::npos) << what;
    EXPECT_NE(what.find("64 MiB"), std::string::npos) << what;
  }
  SgmConfig bad;
  bad.paths = 6;
  EXPECT_THROW(m.init(bad, 320, 240), std::invalid_argument);
  bad = SgmConfig{};
  bad.p2 = bad.p1;
  EXPECT_THROW(m.init(bad, 320, 240), std::invalid_argument);
  bad = SgmConfig{};
  bad.num_disparities = 400;
  EXPECT_THROW(m.init(bad, 320, 240), std::invalid_argument);  // wider than the image
}

}  // namespace
}  // namespace stereonav::stereo
