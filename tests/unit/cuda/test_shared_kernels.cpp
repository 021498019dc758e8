// Host tests of the per-element functions the CPU stages and the CUDA kernels share
// (STEREONAV_HD: voxel_key.h, point_filter_kernel.h, plane_math.h, grid_cell.h). They run without a
// GPU, in every build: what they check is the very code the kernels compile.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <utility>
#include <vector>

#include "stereonav/algo/filter/point_filter.h"
#include "stereonav/algo/filter/point_filter_kernel.h"
#include "stereonav/algo/filter/voxel_grid.h"
#include "stereonav/algo/filter/voxel_key.h"
#include "stereonav/algo/map/grid_cell.h"
#include "stereonav/algo/segment/plane_math.h"

namespace stereonav {
namespace {

// A small deterministic generator (splitmix64) for random inputs.
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float uniform(float lo, float hi) { return lo + (hi - lo) * static_cast<float>(next() >> 40) / 16777216.0f; }
};

std::uint32_t bits_of(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

TEST(VoxelKey, FloorToIntIsStdFloor) {
  Rng rng{1};
  const float specials[] = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, -0.5f, 1e-30f, -1e-30f, 1048575.9f, -1048576.0f,
                            std::nextafter(1.0f, 0.0f), std::nextafter(-1.0f, 0.0f), 2.0e9f, -2.0e9f};
  for (float v : specials) EXPECT_EQ(filter::voxel_key::floor_to_int(v), static_cast<std::int32_t>(std::floor(v))) << v;
  for (int i = 0; i < 200000; ++i) {
    const float v = rng.uniform(-3.0e6f, 3.0e6f) * (i % 3 == 0 ? 1e-3f : 1.0f);
    ASSERT_EQ(filter::voxel_key::floor_to_int(v), static_cast<std::int32_t>(std::floor(v))) << v;
  }
}

TEST(VoxelKey, PackIsInjectiveAndNeverEmpty) {
  const std::int32_t lim = filter::voxel_key::kKeyBias;
  const std::int32_t edges[] = {-lim, -lim + 1, -1, 0, 1, lim - 2, lim - 1};
  std::set<std::uint64_t> keys;
  for (std::int32_t x : edges) {
    for (std::int32_t y : edges) {
      for (std::int32_t z : edges) {
        const std::uint64_t k = filter::voxel_key::pack(x, y, z);
        EXPECT_NE(k, filter::voxel_key::kEmpty);
        EXPECT_LT(k, std::uint64_t{1} << 63);
        keys.insert(k);
      }
    }
  }
  EXPECT_EQ(keys.size(), 7u * 7u * 7u);
}

TEST(VoxelKey, IndexOfRefusesNanAndOutOfRange) {
  std::int32_t ix = 7, iy = 7, iz = 7;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(filter::voxel_key::index_of(20.0f, nan, 0.0f, 0.0f, ix, iy, iz));
  EXPECT_FALSE(filter::voxel_key::index_of(20.0f, 0.0f, 1.0e6f, 0.0f, ix, iy, iz));  // 2e7 voxels > 2^20
  EXPECT_EQ(ix, 7);
  ASSERT_TRUE(filter::voxel_key::index_of(20.0f, -0.01f, 0.05f, 0.0499f, ix, iy, iz));
  EXPECT_EQ(ix, -1);
  EXPECT_EQ(iy, 1);
  EXPECT_EQ(iz, 0);
}

TEST(VoxelKey, VoxelGridUsesTheSharedFunctions) {
  filter::VoxelGrid grid(filter::VoxelGridConfig{0.05f, 1024});
  Rng rng{2};
  for (int i = 0; i < 10000; ++i) {
    const float x = rng.uniform(-30, 30), y = rng.uniform(-30, 30), z = rng.uniform(-3, 3);
    std::int32_t a[3], b[3];
    ASSERT_TRUE(grid.index_of(x, y, z, a[0], a[1], a[2]));
    ASSERT_TRUE(filter::voxel_key::index_of(grid.inverse_leaf(), x, y, z, b[0], b[1], b[2]));
    EXPECT_EQ(a[0], b[0]);
    EXPECT_EQ(a[1], b[1]);
    EXPECT_EQ(a[2], b[2]);
    EXPECT_EQ(filter::VoxelGrid::pack(a[0], a[1], a[2]), filter::voxel_key::pack(b[0], b[1], b[2]));
  }
}

filter::PointFilterKernel tilted_kernel(bool passthrough) {
  cloud::Extrinsics e;
  e.height_m = 0.8f;
  e.pitch_rad = deg_to_rad(12.0f);
  e.roll_rad = deg_to_rad(1.5f);
  filter::FilterConfig c;
  c.passthrough = passthrough;
  return filter::PointFilterKernel::make(cloud::optical_to_robot(e), c);
}

TEST(PreparePoint, MatchesTheKernelsPerPointTests) {
  for (bool passthrough : {true, false}) {
    const filter::PointFilterKernel k = tilted_kernel(passthrough);
    Rng rng{3};
    for (int i = 0; i < 100000; ++i) {
      const float x = rng.uniform(-25, 25), y = rng.uniform(-5, 5), z = rng.uniform(-1, 25);
      const filter::PreparedPoint p = filter::prepare_point<true>(k, 20.0f, x, y, z);
      float rx, ry, rz;
      k.to_robot(x, y, z, rx, ry, rz);
      ASSERT_EQ(p.valid, k.valid(x, y, z));
      ASSERT_EQ(p.kept, k.valid(x, y, z) && k.in_band(rz));
      ASSERT_EQ(bits_of(p.x), bits_of(rx));
      ASSERT_EQ(bits_of(p.y), bits_of(ry));
      ASSERT_EQ(bits_of(p.z), bits_of(rz));
      ASSERT_TRUE(p.in_key);
      std::int32_t ix, iy, iz;
      ASSERT_TRUE(filter::voxel_key::index_of(20.0f, rx, ry, rz, ix, iy, iz));
      ASSERT_EQ(p.ix, ix);
      ASSERT_EQ(p.iy, iy);
      ASSERT_EQ(p.iz, iz);
    }
  }
}

TEST(PreparePoint, KeyRangeCheckOnlyMattersOutsideTheKey) {
  const filter::PointFilterKernel k = tilted_kernel(false);
  Rng rng{4};
  for (int i = 0; i < 20000; ++i) {
    const float x = rng.uniform(-19, 19), y = rng.uniform(-19, 19), z = rng.uniform(-19, 19);
    const filter::PreparedPoint a = filter::prepare_point<true>(k, 20.0f, x, y, z), b = filter::prepare_point<false>(k, 20.0f, x, y, z);
    ASSERT_EQ(a.kept && a.in_key, b.kept && b.in_key);
    if (a.kept) {
      ASSERT_EQ(a.ix, b.ix);
      ASSERT_EQ(a.iy, b.iy);
      ASSERT_EQ(a.iz, b.iz);
    }
  }
  // A kept point beyond the 21-bit key (tiny leaf): kept, not in the key, indices zeroed.
  const filter::PreparedPoint far = filter::prepare_point<true>(k, 1.0e5f, 0.0f, 0.0f, 15.0f);
  EXPECT_TRUE(far.kept);
  EXPECT_FALSE(far.in_key);
  EXPECT_EQ(far.ix, 0);
}

TEST(PreparePoint, NanAndInfAreNeverValid) {
  const filter::PointFilterKernel k = tilted_kernel(true);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (const auto& p : {std::vector<float>{nan, 0, 1}, {0, nan, 1}, {0, 0, nan}, {inf, 0, 1}, {0, -inf, 1},
                        {1e30f, 0, 1}}) {
    const filter::PreparedPoint q = filter::prepare_point<true>(k, 20.0f, p[0], p[1], p[2]);
    EXPECT_FALSE(q.valid);
    EXPECT_FALSE(q.kept);
  }
}

// Eigen's NEON/FMA packets fuse multiply-adds (vfmaq) whatever -ffp-contract says, so off x86-64's
// plain SSE the reference itself moves by a rounding or two; our scalar code never fuses.
#if defined(__FMA__) || defined(__ARM_FEATURE_FMA)
constexpr bool kExactEigen = false;
#else
constexpr bool kExactEigen = true;
#endif

TEST(PlaneMath, FromPointsMatchesEigen) {
  Rng rng{5};
  int planes = 0;
  for (int i = 0; i < 200000; ++i) {
    const float scale = (i % 4 == 0) ? 0.01f : 5.0f;
    float p[3][3];
    for (auto& q : p) {
      for (float& c : q) c = rng.uniform(-scale, scale);
    }
    if (i % 7 == 0) std::memcpy(p[2], p[1], sizeof p[1]);  // degenerate: repeated point
    const Eigen::Vector3f p0(p[0][0], p[0][1], p[0][2]), p1(p[1][0], p[1][1], p[1][2]), p2(p[2][0], p[2][1], p[2][2]);
    const Eigen::Vector3f nrm = (p1 - p0).cross(p2 - p0);
    const float len = nrm.norm();
    float n[3], d = 0.0f;
    const bool ok = segment::plane_math::from_points(p[0], p[1], p[2], n, d);
    ASSERT_EQ(ok, len > 1e-6f);
    if (!ok) continue;
    ++planes;
    const Eigen::Vector3f en = nrm / len;
    const float ed = -en.dot(p0);
    if (kExactEigen) {
      ASSERT_EQ(bits_of(n[0]), bits_of(en.x()));
      ASSERT_EQ(bits_of(n[1]), bits_of(en.y()));
      ASSERT_EQ(bits_of(n[2]), bits_of(en.z()));
      ASSERT_EQ(bits_of(d), bits_of(ed));
    } else {
      // Each result is a difference or sum that may cancel, so bound it by its terms' size (a few
      // roundings of them), not by ulps of a result near 0.
      const float u[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
      const float v[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
      const float tol = 8.0f * std::numeric_limits<float>::epsilon();
      float d_terms = 0.0f;  // d = -n·p0 inherits each component's error, times |p0|
      for (int c = 0; c < 3; ++c) {
        const int a = (c + 1) % 3, b = (c + 2) % 3;
        const float terms = (std::fabs(u[a] * v[b]) + std::fabs(u[b] * v[a])) / len + std::fabs(en[c]);
        ASSERT_LE(std::fabs(n[c] - en[c]), tol * terms) << "component " << c;
        d_terms += terms * std::fabs(p[0][c]);
      }
      ASSERT_LE(std::fabs(d - ed), tol * d_terms);
    }
  }
  EXPECT_GT(planes, 100000);
}

TEST(PlaneMath, InlierTest) {
  // z = 0.5: n = (0, 0, 1), d = -0.5.
  EXPECT_TRUE(segment::plane_math::inlier(0, 0, 1, -0.5f, 0.02f, 3.0f, -2.0f, 0.51f));
  EXPECT_TRUE(segment::plane_math::inlier(0, 0, 1, -0.5f, 0.25f, 0.0f, 0.0f, 0.25f));   // exactly on the threshold
  EXPECT_TRUE(segment::plane_math::inlier(0, 0, 1, -0.5f, 0.25f, 0.0f, 0.0f, 0.75f));
  EXPECT_FALSE(segment::plane_math::inlier(0, 0, 1, -0.5f, 0.02f, 0.0f, 0.0f, 0.53f));
  EXPECT_FALSE(segment::plane_math::inlier(0, 0, 1, -0.5f, 0.02f, 0.0f, 0.0f, std::numeric_limits<float>::quiet_NaN()));
  // The "no plane" marker the GPU gives unusable samples has no inliers at all.
  EXPECT_FALSE(segment::plane_math::inlier(0, 0, 0, std::numeric_limits<float>::infinity(), 1.0f, 0, 0, 0));
  EXPECT_FLOAT_EQ(segment::plane_math::signed_distance(0.6f, 0.8f, 0.0f, 1.0f, 1.0f, 1.0f, 9.0f), 2.4f);
}

// The CPU's masked walk for rays with both ends inside (OccupancyGrid::cast_ray), as a reference.
std::vector<std::pair<int, int>> reference_walk(int i0, int j0, int ei, int ej) {
  std::vector<std::pair<int, int>> cells;
  const int dx = std::abs(ei - i0), dy = std::abs(ej - j0);
  int rem = dx + dy;
  if (rem == 0) return cells;
  const int si = ei > i0 ? 1 : -1, sj = ej > j0 ? 1 : -1;
  int bx = dy, by = dx, i = i0, j = j0;
  for (;;) {
    cells.emplace_back(i, j);
    const int diff = bx - by;
    const int mx = ~((-diff) >> 31), my = ~(diff >> 31);
    i += si & mx;
    j += sj & my;
    bx += (2 * dy) & mx;
    by += (2 * dx) & my;
    rem += mx + my;
    if (rem <= 0) break;
  }
  return cells;
}

TEST(GridCell, ClippedWalkMatchesTheUnclippedWalkInside) {
  Rng rng{6};
  for (int r = 0; r < 20000; ++r) {
    const int w = 50, h = 37;
    const int i0 = static_cast<int>(rng.next() % 80) - 15, j0 = static_cast<int>(rng.next() % 70) - 15;
    const int ei = static_cast<int>(rng.next() % 80) - 15, ej = static_cast<int>(rng.next() % 70) - 15;
    std::vector<std::pair<int, int>> want;
    for (const auto& c : reference_walk(i0, j0, ei, ej)) {
      if (c.first >= 0 && c.second >= 0 && c.first < w && c.second < h) want.push_back(c);
    }
    std::vector<std::pair<int, int>> got;
    const unsigned n = map::grid_cell::walk_ray_clipped(i0, j0, ei, ej, w, h, [&](int i, int j) { got.emplace_back(i, j); });
    ASSERT_EQ(got, want) << i0 << "," << j0 << " -> " << ei << "," << ej;
    ASSERT_EQ(n, got.size());
  }
}

TEST(GridCell, WalkStepsToNeighboursAndStopsBeforeTheEnd) {
  std::vector<std::pair<int, int>> got;
  map::grid_cell::walk_ray_clipped(0, 0, 3, 2, 10, 10, [&](int i, int j) { got.emplace_back(i, j); });
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.front(), std::make_pair(0, 0));
  for (std::size_t k = 1; k < got.size(); ++k) {
    EXPECT_LE(std::abs(got[k].first - got[k - 1].first), 1);
    EXPECT_LE(std::abs(got[k].second - got[k - 1].second), 1);
  }
  EXPECT_NE(got.back(), std::make_pair(3, 2));
  EXPECT_EQ(map::grid_cell::walk_ray_clipped(4, 4, 4, 4, 10, 10, [](int, int) {}), 0u);
}

TEST(GridCell, RayEndClipsToTheRayLength) {
  int ei = 0, ej = 0;
  EXPECT_FALSE(map::grid_cell::ray_end(12.3f, 7.9f, 10.5f, 5.5f, 100.0f, 10.0f, ei, ej));
  EXPECT_EQ(ei, 12);
  EXPECT_EQ(ej, 7);
  EXPECT_TRUE(map::grid_cell::ray_end(110.5f, 5.5f, 10.5f, 5.5f, 100.0f, 10.0f, ei, ej));
  EXPECT_EQ(ei, 20);
  EXPECT_EQ(ej, 5);
  // A huge coordinate: clipped in double, no overflow.
  EXPECT_TRUE(map::grid_cell::ray_end(1e30f, 5.5f, 10.5f, 5.5f, 100.0f, 10.0f, ei, ej));
  EXPECT_EQ(ei, 20);
}

TEST(GridCell, AffineAndInside) {
  const map::grid_cell::GridAffine m{10.0f, 0.0f, 5.0f, 0.0f, 10.0f, 2.0f};
  float gx, gy;
  m.to_grid(0.25f, -0.1f, gx, gy);
  EXPECT_FLOAT_EQ(gx, 7.5f);
  EXPECT_FLOAT_EQ(gy, 1.0f);
  EXPECT_TRUE(map::grid_cell::inside(gx, gy, 8.0f, 2.0f));
  EXPECT_FALSE(map::grid_cell::inside(gx, gy, 7.5f, 2.0f));
  EXPECT_FALSE(map::grid_cell::inside(std::numeric_limits<float>::quiet_NaN(), 0.0f, 8.0f, 2.0f));
  EXPECT_EQ(map::grid_cell::floor_int(-0.5f), -1);
  EXPECT_EQ(map::grid_cell::floor_int(3.0f), 3);
}

}  // namespace
}  // namespace stereonav
