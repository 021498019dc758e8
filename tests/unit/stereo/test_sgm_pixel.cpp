// The semi-global matcher's shared per-pixel rules (algo/stereo/sgm_pixel.h) on the host: each rule
// against its definition, and the GPU's decomposition of the matcher (one thread per pixel for
// census, costs, selection, left-right check and median; path lines walked one direction at a time
// with the sums added up, as cuda/src/sgm.cu does) run here serially and compared bit for bit with
// the CPU SgmMatcher (scalar reference) on rendered and real pairs. No GPU is needed: what this
// cannot check is the kernels' parallel mechanics (tests/gpu/test_gpu_sgm.cpp does, on a device).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "sgm_test_cases.h"
#include "shared_data.h"
#include "stereo_test_scene.h"
#include "stereonav/algo/stereo/sgm_pixel.h"
#include "stereonav/stereo/sgm_matcher.h"

namespace stereonav::stereo {
namespace {

namespace px = sgm_pixel;

std::uint32_t mix(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  return h ^ (h >> 16);
}

TEST(SgmPixel, CensusPairsAreTheDocumentedWindows) {
  // 5x5: every non-centre offset once, compared with the centre.
  std::set<std::pair<int, int>> seen;
  for (int b = 0; b < px::census_bits(px::CensusWindow::k5x5); ++b) {
    const px::CensusPair q = px::census_pair(px::CensusWindow::k5x5, b);
    EXPECT_EQ(q.by, 0);
    EXPECT_EQ(q.bx, 0);
    EXPECT_LE(std::abs(q.ay), 2);
    EXPECT_LE(std::abs(q.ax), 2);
    seen.insert({q.ay, q.ax});
  }
  EXPECT_EQ(seen.size(), 24u);
  EXPECT_EQ(seen.count({0, 0}), 0u);
  // 9x7 centre-symmetric: 31 pairs (-o, o), each unordered pair once, inside 9 wide x 7 high.
  seen.clear();
  for (int b = 0; b < px::census_bits(px::CensusWindow::kCs9x7); ++b) {
    const px::CensusPair q = px::census_pair(px::CensusWindow::kCs9x7, b);
    EXPECT_EQ(q.ay, -q.by);
    EXPECT_EQ(q.ax, -q.bx);
    EXPECT_LE(std::abs(q.by), 3);
    EXPECT_LE(std::abs(q.bx), 4);
    EXPECT_TRUE(q.by > 0 || (q.by == 0 && q.bx > 0)) << "bit " << b;  // the upper half: no pair twice
    seen.insert({q.by, q.bx});
  }
  EXPECT_EQ(seen.size(), 31u);
}

TEST(SgmPixel, HammingCostAndTheBorderRule) {
  const std::uint32_t right[4] = {0u, 0xFFu, 0x0Fu, 0xFFFFFFFFu};
  EXPECT_EQ(px::matching_cost(0x0Fu, right, 3, 0), 28);  // popcount(0x0F ^ 0xFFFFFFFF)
  EXPECT_EQ(px::matching_cost(0x0Fu, right, 3, 1), 0);
  EXPECT_EQ(px::matching_cost(0x0Fu, right, 3, 3), 4);
  EXPECT_EQ(px::matching_cost(0x0Fu, right, 3, 4), px::kBorderCost);  // right pixel left of the image
  EXPECT_GT(static_cast<int>(px::kBorderCost), px::census_bits(px::CensusWindow::kCs9x7));
}

TEST(SgmPixel, PathStepIsTheMinimumOfTheFourTermsAndSaturationNeverChangesIt) {
  for (std::uint32_t i = 0; i < 200000; ++i) {
    const std::uint32_t h = mix(i);
    const int p1 = static_cast<int>(h % 40), p2 = p1 + 1 + static_cast<int>((h >> 8) % (px::kMaxP2 - p1));
    const int lm = static_cast<int>(mix(h) & 0xFF), l0 = static_cast<int>((mix(h) >> 8) & 0xFF);
    const int lp = static_cast<int>((mix(h) >> 16) & 0xFF);
    const int min_prev = std::min({lm, l0, lp, static_cast<int>((mix(h) >> 24) & 0xFF)});
    const int cost = static_cast<int>(mix(h + 1) % 33);
    const int want = cost + std::min({l0, lm + p1, lp + p1, min_prev + p2}) - min_prev;
    EXPECT_EQ(px::path_step(cost, lm, l0, lp, p1, px::path_base(min_prev, p2), min_prev), want) << i;
    EXPECT_LE(want, 255);  // a path value is a byte
  }
  // A path's start: the zero predecessor with sentinels gives the cost itself.
  EXPECT_EQ(px::path_step(17, px::kSentinel, 0, 0, 10, px::path_base(0, 120), 0), 17);
}

TEST(SgmPixel, AdaptedP2FallsWithTheGradientButStaysAboveP1) {
  EXPECT_EQ(px::adapted_p2(10, 120, 16, 0), 120);
  EXPECT_EQ(px::adapted_p2(10, 120, 16, 16), 60);
  EXPECT_EQ(px::adapted_p2(10, 120, 16, 255), 11);  // 120 * 16 / 271 = 7, raised to P1 + 1
  EXPECT_EQ(px::adapted_p2(10, 120, 0, 200), 120);  // k = 0: off
}

TEST(SgmPixel, RivalMaxIsTheUniquenessInequality) {
  for (int u = 0; u < 100; u += 3) {
    for (int best = 0; best < 600; best += 7) {
      const int thr = px::rival_max(best, u);
      for (int s = 0; s < 700; ++s) {
        const bool rival = u > 0 && s * (100 - u) < best * 100;
        EXPECT_EQ(s <= thr, rival) << "u " << u << " best " << best << " s " << s;
      }
    }
  }
}

TEST(SgmPixel, SubpixelParabolaRoundsToTheNearestSixteenth) {
  EXPECT_EQ(px::subpixel16(10, 0, 10), 0);
  EXPECT_EQ(px::subpixel16(10, 0, 30), -4);  // vertex at -0.25 px
  EXPECT_EQ(px::subpixel16(30, 0, 10), 4);
  EXPECT_EQ(px::subpixel16(5, 5, 5), 0);     // flat: no valley
  for (int cm = 0; cm < 60; ++cm) {
    for (int cp = 0; cp < 60; ++cp) {
      const int best = std::min(cm, cp) / 2;
      const int got = px::subpixel16(cm, best, cp);
      EXPECT_EQ(got, -px::subpixel16(cp, best, cm));  // symmetric
      const int denom = cm + cp - 2 * best;
      if (denom <= 0) continue;
      const double exact = 8.0 * (cm - cp) / denom;
      EXPECT_LE(std::abs(got - exact), 0.5 + 1e-9) << cm << " " << cp;
      EXPECT_LE(std::abs(got), 8);
    }
  }
}

TEST(SgmPixel, SelectionRefusesTheEndOfTheRangeAndRivals) {
  std::int16_t s[6] = {50, 40, 10, 30, 60, 70};
  EXPECT_EQ(px::select_at(s, 100, 6, 5), 2 * 16 + px::subpixel16(40, 10, 30));
  EXPECT_EQ(px::select_at(s, 2, 6, 5), px::kNoMatch);  // d = x = 2 is the end of the range there
  s[5] = 10;                                           // a rival far from the best (first minimum kept)
  EXPECT_EQ(px::select_at(s, 100, 6, 5), px::kNoMatch);
  EXPECT_EQ(px::select_at(s, 100, 6, 0), 2 * 16 + px::subpixel16(40, 10, 30));  // uniqueness off
}

TEST(SgmPixel, RightDisparityTakesTheLowestOfferTiesToTheLargestDAndTheCheckRoundsD) {
  const int w = 4, nd = 3;
  std::vector<std::int16_t> row(static_cast<std::size_t>(w) * nd, 100);
  // Right pixel 1 is offered S(1, 0), S(2, 1), S(3, 2).
  row[1 * nd + 0] = 20;
  row[2 * nd + 1] = 20;
  row[3 * nd + 2] = 30;
  EXPECT_EQ(px::right_disparity_at(row.data(), w, nd, 1), 1);
  row[3 * nd + 2] = 20;
  EXPECT_EQ(px::right_disparity_at(row.data(), w, nd, 1), 2);
  EXPECT_EQ(px::right_disparity_at(row.data(), w, nd, 3), 0);  // only d = 0 reaches the last column
  EXPECT_TRUE(px::right_offer_wins(5, 0, 6, 2));
  EXPECT_FALSE(px::right_offer_wins(5, 1, 5, 2));
  const std::int16_t rd[4] = {0, 2, 1, -1};  // right pixels' disparities
  EXPECT_EQ(px::lr_checked_at(2 * 16, rd, 3, 1), 2 * 16);              // lands on right pixel 1, which says 2
  EXPECT_EQ(px::lr_checked_at(3 * 16, rd, 3, 1), px::kNoMatch);        // right pixel 0 says 0
  EXPECT_EQ(px::lr_checked_at(2 * 16 + 7, rd, 3, 1), 2 * 16 + 7);      // rounds to 2
  EXPECT_EQ(px::lr_checked_at(2 * 16 + 8, rd, 3, 1), px::kNoMatch);    // rounds to 3
  EXPECT_EQ(px::lr_checked_at(16, rd, 2, 1), 16);                      // |2 - 1| <= 1
  EXPECT_EQ(px::lr_checked_at(16, rd, 2, 0), px::kNoMatch);
  EXPECT_EQ(px::lr_checked_at(0, rd, 3, 1), px::kNoMatch);             // no right disparity there
  EXPECT_EQ(px::lr_checked_at(px::kNoMatch, rd, 2, 1), px::kNoMatch);
  EXPECT_EQ(px::lr_checked_at(16, rd, 2, -1), 16);  // off
}

TEST(SgmPixel, Median9IsTheMedian) {
  for (std::uint32_t i = 0; i < 20000; ++i) {
    std::int16_t p[9], q[9];
    for (int k = 0; k < 9; ++k) {
      p[k] = static_cast<std::int16_t>(static_cast<int>(mix(i * 9 + static_cast<std::uint32_t>(k)) % 64) - 16);
      q[k] = p[k];
    }
    std::nth_element(q, q + 4, q + 9);
    EXPECT_EQ(px::median9(p), q[4]);
  }
}

TEST(SgmPixel, PathLinesCoverEveryPixelOnceAndStartAtTheEdge) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{7, 5}, {5, 9}, {16, 16}, {33, 8}}) {
    for (int k = 0; k < 8; ++k) {
      int dx = 0, dy = 0;
      px::path_direction(8, k, &dx, &dy);
      std::vector<int> hits(static_cast<std::size_t>(w) * h, 0);
      for (int line = 0; line < px::path_lines(w, h, dx, dy); ++line) {
        int x = 0, y = 0;
        px::path_line_start(line, w, h, dx, dy, &x, &y);
        const int xp = x - dx, yp = y - dy;
        EXPECT_TRUE(xp < 0 || xp >= w || yp < 0 || yp >= h) << "line " << line << " of direction " << k;
        for (; x >= 0 && x < w && y >= 0 && y < h; x += dx, y += dy) ++hits[static_cast<std::size_t>(y) * w + x];
      }
      for (int v : hits) EXPECT_EQ(v, 1) << w << "x" << h << " direction " << k;
    }
  }
}

// ---- The GPU's decomposition on the host -------------------------------------------------------

struct Views {
  int w, h;
  const std::uint8_t *left, *right;
  std::size_t stride;
};

px::CensusWindow window_of(SgmCensus c) { return c == SgmCensus::k5x5 ? px::CensusWindow::k5x5 : px::CensusWindow::kCs9x7; }

// cuda/src/sgm.cu's stages in its order, each kernel's per-thread function run over its threads.
std::vector<std::int16_t> gpu_model(const SgmConfig& c, const Views& v) {
  const int w = v.w, h = v.h, nd = c.num_disparities;
  const std::size_t n = static_cast<std::size_t>(w) * h, und = static_cast<std::size_t>(nd);
  std::vector<std::uint8_t> l(n), r(n);  // the device copies are dense
  for (int y = 0; y < h; ++y) {
    std::copy(v.left + y * v.stride, v.left + y * v.stride + w, l.begin() + static_cast<std::ptrdiff_t>(y) * w);
    std::copy(v.right + y * v.stride, v.right + y * v.stride + w, r.begin() + static_cast<std::ptrdiff_t>(y) * w);
  }
  std::vector<std::uint32_t> cl(n), cr(n);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      cl[static_cast<std::size_t>(y) * w + x] = px::census_at(l.data(), w, w, h, x, y, window_of(c.census));
      cr[static_cast<std::size_t>(y) * w + x] = px::census_at(r.data(), w, w, h, x, y, window_of(c.census));
    }
  }
  std::vector<std::uint8_t> cost(n * und);
  for (std::size_t i = 0; i < cost.size(); ++i) {
    const std::size_t pix = i / und, y = pix / w;
    cost[i] = static_cast<std::uint8_t>(
        px::matching_cost(cl[pix], cr.data() + y * w, static_cast<int>(pix - y * w), static_cast<int>(i % und)));
  }
  std::int16_t lut[256];
  for (int g = 0; g < 256; ++g) lut[g] = static_cast<std::int16_t>(px::adapted_p2(c.p1, c.p2, c.p2_gradient_k, g));
  std::vector<std::int16_t> sums(n * und);
  std::vector<std::uint8_t> slots(2 * (und + 2));
  for (int k = 0; k < c.paths; ++k) {
    int dx = 0, dy = 0;
    px::path_direction(c.paths, k, &dx, &dy);
    for (int line = 0; line < px::path_lines(w, h, dx, dy); ++line) {
      std::uint8_t* prev = slots.data();
      std::uint8_t* cur = prev + und + 2;
      std::fill(slots.begin(), slots.end(), 0);
      prev[0] = cur[0] = prev[und + 1] = cur[und + 1] = px::kSentinel;
      int x = 0, y = 0, min_prev = 0;
      px::path_line_start(line, w, h, dx, dy, &x, &y);
      for (bool start = true; x >= 0 && x < w && y >= 0 && y < h; start = false, x += dx, y += dy) {
        const int p2 = start ? c.p2 : lut[std::abs(l[static_cast<std::size_t>(y) * w + x] - l[static_cast<std::size_t>(y - dy) * w + (x - dx)])];
        const int base = px::path_base(min_prev, p2);
        const std::size_t pix = (static_cast<std::size_t>(y) * w + x) * und;
        int mn = 255;
        for (int d = 0; d < nd; ++d) {
          const int val = px::path_step(cost[pix + d], prev[d], prev[d + 1], prev[d + 2], c.p1, base, min_prev);
          cur[d + 1] = static_cast<std::uint8_t>(val);
          sums[pix + d] = static_cast<std::int16_t>(k > 0 ? sums[pix + d] + val : val);
          mn = std::min(mn, val);
        }
        min_prev = mn;
        std::swap(prev, cur);
      }
    }
  }
  std::vector<std::int16_t> rd(n), raw(n), out(n);
  for (int y = 0; y < h; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      rd[row + x] = static_cast<std::int16_t>(px::right_disparity_at(sums.data() + row * und, w, nd, x));
      raw[row + x] = px::select_at(sums.data() + (row + x) * und, x, nd, c.uniqueness_ratio);
    }
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::int16_t& d = raw[static_cast<std::size_t>(y) * w + x];
      d = px::lr_checked_at(d, rd.data() + static_cast<std::size_t>(y) * w, x, c.disp12_max_diff);
    }
  }
  if (!c.median) return raw;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out[static_cast<std::size_t>(y) * w + x] = px::median_at(raw.data(), w, w, h, x, y);
  return out;
}

std::vector<std::int16_t> cpu(const SgmConfig& c, const Views& v) {
  SgmMatcher m;
  m.init(c, v.w, v.h);
  std::vector<std::int16_t> out(static_cast<std::size_t>(v.w) * v.h);
  m.compute(v.left, v.stride, v.right, v.stride, out.data(), static_cast<std::size_t>(v.w));
  return out;
}

void expect_model_matches_cpu(const SgmConfig& c, const Views& v, const std::string& what) {
  const std::vector<std::int16_t> a = cpu(c, v), b = gpu_model(c, v);
  std::size_t differ = 0, valid = 0, first = a.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    valid += a[i] != px::kNoMatch ? 1 : 0;
    if (a[i] != b[i] && differ++ == 0) first = i;
  }
  EXPECT_EQ(differ, 0u) << what << ": first at x " << (first % v.w) << " y " << (first / v.w) << " cpu "
                        << (first < a.size() ? a[first] : 0) << " model " << (first < a.size() ? b[first] : 0);
  EXPECT_GT(valid, a.size() / 2) << what << ": a matcher that finds nothing would agree trivially";
}

TEST(SgmGpuModel, MatchesTheCpuMatcherOnTheRenderedRoom) {
  for (const auto& [w, c] : test::sgm_room_cases()) {
    const test::RenderedPair p = test::render_test_pair(test::scaled_camera(w));
    const hal::ImageView l = p.left.view(), r = p.right.view();
    expect_model_matches_cpu(c, Views{l.width, l.height, l.data, r.data, l.stride},
                             std::to_string(l.width) + "x" + std::to_string(l.height) + " nd " +
                                 std::to_string(c.num_disparities) + " paths " + std::to_string(c.paths));
  }
}

TEST(SgmGpuModel, MatchesTheCpuMatcherOnMiddleburyCones) {
  const std::string dir = test::shared_data("middlebury/cones/");
  STEREONAV_REQUIRE_SHARED_DATA(dir + "im2.png");
  const cv::Mat l = cv::imread(dir + "im2.png", cv::IMREAD_GRAYSCALE), r = cv::imread(dir + "im6.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(l.empty());
  ASSERT_FALSE(r.empty());
  ASSERT_EQ(l.step, r.step);
  for (const SgmConfig& c : {test::sgm_case(64, 4, SgmCensus::k5x5), test::sgm_case(64, 5, SgmCensus::k5x5),
                            test::sgm_case(64, 8, SgmCensus::kCs9x7)}) {
    expect_model_matches_cpu(c, Views{l.cols, l.rows, l.data, r.data, l.step}, "cones, paths " + std::to_string(c.paths));
  }
}

}  // namespace
}  // namespace stereonav::stereo
