// The distance transform is exact: equal to brute force for both metrics, on awkward sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "stereonav/algo/plan/distance_transform.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::plan {
namespace {

map::GridGeometry geometry(int w, int h) {
  map::GridGeometry g;
  g.width = w;
  g.height = h;
  g.resolution_m = 0.05f;
  return g;
}

// Squared distance (cells^2) by brute force; the border counts as blocked when asked.
float brute(const std::vector<std::uint8_t>& b, int w, int h, int i, int j, DistanceTo m, bool border) {
  auto axis = [&](int d) -> float {
    d = d < 0 ? -d : d;
    if (m == DistanceTo::kCellCentres) return static_cast<float>(d * d);
    const float e = d - 0.5f;
    return d == 0 ? 0.0f : e * e;
  };
  float best = DistanceTransform::kInfinity;
  const int lo_i = border ? -1 : 0, hi_i = border ? w : w - 1, lo_j = border ? -1 : 0, hi_j = border ? h : h - 1;
  for (int y = lo_j; y <= hi_j; ++y) {
    for (int x = lo_i; x <= hi_i; ++x) {
      const bool inside = x >= 0 && y >= 0 && x < w && y < h;
      if (inside ? b[static_cast<std::size_t>(y * w + x)] == 0 : !border) continue;
      const float d = axis(x - i) + axis(y - j);
      best = d < best ? d : best;
    }
  }
  return best;
}

struct Case {
  int w, h;
  double density;
  DistanceTo metric;
  bool border;
};

class DistanceTransformExact : public ::testing::TestWithParam<Case> {};

TEST_P(DistanceTransformExact, EqualsBruteForceEverywhere) {
  const Case c = GetParam();
  std::mt19937 rng(static_cast<unsigned>(c.w * 131 + c.h));
  std::bernoulli_distribution blocked(c.density);
  std::vector<std::uint8_t> b(static_cast<std::size_t>(c.w * c.h));
  for (auto& v : b) v = blocked(rng) ? 1 : 0;
  DistanceTransform dt(c.w, c.h);
  map::Grid<float> out(geometry(c.w, c.h));
  ASSERT_EQ(dt.squared(b.data(), geometry(c.w, c.h), c.metric, c.border, &out), Status::kOk);
  for (int j = 0; j < c.h; ++j) {
    for (int i = 0; i < c.w; ++i) {
      const float e = brute(b, c.w, c.h, i, j, c.metric, c.border);
      if (e >= DistanceTransform::kInfinity) {
        EXPECT_GE(out.at(i, j), DistanceTransform::kInfinity) << i << "," << j;
      } else {
        EXPECT_NEAR(out.at(i, j), e, 1e-3f * (1.0f + e)) << i << "," << j;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    AwkwardSizes, DistanceTransformExact,
    ::testing::Values(Case{31, 17, 0.02, DistanceTo::kCellCentres, false},
                      Case{31, 17, 0.02, DistanceTo::kCellSquares, false},
                      Case{1, 23, 0.1, DistanceTo::kCellSquares, false},
                      Case{23, 1, 0.1, DistanceTo::kCellSquares, true},
                      Case{47, 29, 0.3, DistanceTo::kCellSquares, false},
                      Case{47, 29, 0.005, DistanceTo::kCellSquares, true},
                      Case{47, 29, 0.005, DistanceTo::kCellCentres, true},
                      Case{64, 64, 0.0, DistanceTo::kCellSquares, false},
                      Case{64, 64, 0.0, DistanceTo::kCellSquares, true}));

TEST(DistanceTransform, SquareMetricIsTheDistanceToTheSquaresEdge) {
  // One blocked cell: its right neighbour's centre is half a cell from the square, the diagonal
  // neighbour's centre sqrt(0.5) cells from its corner.
  const int w = 5, h = 5;
  std::vector<std::uint8_t> b(w * h, 0);
  b[2 * w + 2] = 1;
  DistanceTransform dt(w, h);
  map::Grid<float> out(geometry(w, h));
  ASSERT_EQ(dt.squared(b.data(), geometry(w, h), DistanceTo::kCellSquares, false, &out), Status::kOk);
  EXPECT_FLOAT_EQ(out.at(2, 2), 0.0f);
  EXPECT_FLOAT_EQ(out.at(3, 2), 0.25f);
  EXPECT_FLOAT_EQ(out.at(3, 3), 0.5f);
  EXPECT_FLOAT_EQ(out.at(4, 2), 2.25f);
}

TEST(DistanceTransform, RefusesGridsLargerThanItsInitSize) {
  DistanceTransform dt(10, 10);
  std::vector<std::uint8_t> b(11 * 10, 0);
  map::Grid<float> out(geometry(11, 10));
  EXPECT_EQ(dt.squared(b.data(), geometry(11, 10), DistanceTo::kCellSquares, false, &out), Status::kInvalidArgument);
  map::Grid<float> small(geometry(5, 5));
  EXPECT_EQ(dt.squared(b.data(), geometry(10, 10), DistanceTo::kCellSquares, false, &small), Status::kInvalidArgument);
}

TEST(DistanceTransform, AllocatesNothing) {
  const int w = 200, h = 150;
  std::vector<std::uint8_t> b(w * h, 0);
  for (int k = 0; k < w * h; k += 97) b[static_cast<std::size_t>(k)] = 1;
  DistanceTransform dt(w, h);
  map::Grid<float> out(geometry(w, h));
  hal::alloc_guard::Scope s;
  for (int r = 0; r < 5; ++r) {
    ASSERT_EQ(dt.squared(b.data(), geometry(w, h), DistanceTo::kCellSquares, r % 2 == 0, &out), Status::kOk);
  }
  EXPECT_EQ(s.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::plan
