// A costmap rebuilt after a local change recomputes only the cells within the clearance cap of the
// change, and gives bit for bit what a whole build from scratch gives; nothing when nothing changed.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "grid_builders.h"
#include "stereonav/algo/plan/costmap.h"
#include "stereonav/algo/plan/distance_transform.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::plan {
namespace {

using map::CellState;

// Whether a and b hold identical costs, clearances (bitwise) and blocked cells.
::testing::AssertionResult same(const Costmap& a, const Costmap& b) {
  const map::GridGeometry& g = a.geometry();
  if (g.width != b.geometry().width || g.height != b.geometry().height) {
    return ::testing::AssertionFailure() << "geometry differs";
  }
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const std::size_t k = g.index(i, j);
      const float ca = a.clearance_m().data()[k], cb = b.clearance_m().data()[k];
      if (a.costs().data()[k] != b.costs().data()[k] || std::memcmp(&ca, &cb, sizeof ca) != 0 ||
          a.blocked()[k] != b.blocked()[k]) {
        return ::testing::AssertionFailure() << "cell (" << i << ", " << j << "): cost " << int{a.costs().data()[k]}
                                             << " vs " << int{b.costs().data()[k]} << ", clearance " << ca << " vs "
                                             << cb;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// A random room: walls, boxes, unknown patches.
void random_room(std::mt19937& rng, int w, int h, map::StateGrid* g) {
  test::free_grid(w, h, 0.05f, g);
  std::uniform_real_distribution<float> x(0.0f, 0.05f * w), y(0.0f, 0.05f * h), size(0.05f, 0.8f);
  for (int k = 0; k < 25; ++k) {
    const float x0 = x(rng), y0 = y(rng);
    test::fill_rect(g, x0, y0, x0 + size(rng), y0 + size(rng), k % 4 == 0 ? CellState::kUnknown : CellState::kOccupied);
  }
}

// One local change: a small rectangle set to a state (a box appears, is cleared, turns unknown),
// anywhere, map edges included.
void local_change(std::mt19937& rng, map::StateGrid* g) {
  const map::GridGeometry& geo = g->geometry();
  std::uniform_int_distribution<int> i(-3, geo.width + 2), j(-3, geo.height + 2), size(1, 8), state(0, 2);
  const int i0 = i(rng), j0 = j(rng), sw = size(rng), sh = size(rng);
  const CellState s = state(rng) == 0 ? CellState::kFree : (state(rng) == 1 ? CellState::kOccupied : CellState::kUnknown);
  for (int jj = j0; jj < j0 + sh; ++jj) {
    for (int ii = i0; ii < i0 + sw; ++ii) {
      if (geo.contains(ii, jj)) g->at(ii, jj) = s;
    }
  }
}

struct Case {
  bool allow_unknown;
  float unknown_shadow_m;
  bool stale;
};

class CostmapUpdate : public ::testing::TestWithParam<Case> {};

TEST_P(CostmapUpdate, LocalChangesRecomputeAWindowAndMatchAWholeBuild) {
  const Case p = GetParam();
  std::mt19937 rng(11);
  map::StateGrid g;
  random_room(rng, 320, 240, &g);
  InflationConfig c;
  c.allow_unknown = p.allow_unknown;
  c.unknown_shadow_m = p.unknown_shadow_m;
  std::vector<std::uint8_t> stale(g.size(), 0);
  Costmap inc(320, 240);
  const Point2 robot{2.0f, 2.0f};
  ASSERT_EQ(inc.build(g, c, &robot, p.stale ? stale.data() : nullptr), Status::kOk);
  EXPECT_EQ(inc.last_build().update, Costmap::Update::kFull);
  int windows = 0;
  for (int step = 0; step < 60; ++step) {
    local_change(rng, &g);
    if (p.stale && step % 3 == 0) {
      // A few stale cells near one place (the free floor beside a box that appeared).
      std::uniform_int_distribution<int> ci(0, 309), cj(0, 229), near(0, 9);
      const int i0 = ci(rng), j0 = cj(rng);
      for (int k = 0; k < 6; ++k) stale[g.geometry().index(i0 + near(rng), j0 + near(rng))] ^= 1;
    }
    const std::uint64_t before = inc.build_count();
    ASSERT_EQ(inc.build(g, c, &robot, p.stale ? stale.data() : nullptr), Status::kOk);
    Costmap whole(320, 240);
    ASSERT_EQ(whole.build(g, c, &robot, p.stale ? stale.data() : nullptr), Status::kOk);
    ASSERT_TRUE(same(inc, whole)) << "step " << step;
    const Costmap::BuildInfo& info = inc.last_build();
    if (info.update == Costmap::Update::kUnchanged) {
      EXPECT_EQ(inc.build_count(), before);  // the reachability labels stay valid
    } else {
      EXPECT_EQ(inc.build_count(), before + 1);
    }
    if (info.update == Costmap::Update::kWindow) {
      ++windows;
      EXPECT_LT(info.cells_recomputed, g.size() / 2);
    }
  }
  EXPECT_GT(windows, 30);  // most local changes were windows, not whole builds
}

INSTANTIATE_TEST_SUITE_P(Configs, CostmapUpdate,
                         ::testing::Values(Case{false, 0.0f, false}, Case{true, 0.0f, true}, Case{true, 0.2f, true}));

TEST(CostmapUpdate2, NothingChangedRecomputesNothingAndAConfigChangeRebuildsAll) {
  map::StateGrid g;
  std::mt19937 rng(3);
  random_room(rng, 100, 80, &g);
  Costmap cm(100, 80);
  InflationConfig c;
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  const std::uint64_t n = cm.build_count();
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  EXPECT_EQ(cm.last_build().update, Costmap::Update::kUnchanged);
  EXPECT_EQ(cm.last_build().cells_recomputed, 0u);
  EXPECT_EQ(cm.build_count(), n);
  c.inflation_m = 0.3f;
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  EXPECT_EQ(cm.last_build().update, Costmap::Update::kFull);
  Costmap whole(100, 80);
  ASSERT_EQ(whole.build(g, c), Status::kOk);
  EXPECT_TRUE(same(cm, whole));
  // A failed build forgets: the next one is whole.
  InflationConfig bad = c;
  bad.robot_radius_m = -1.0f;
  EXPECT_EQ(cm.build(g, bad), Status::kInvalidArgument);
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  EXPECT_EQ(cm.last_build().update, Costmap::Update::kFull);
  EXPECT_TRUE(same(cm, whole));
  // A moved map (new origin) is rebuilt whole too.
  map::StateGrid moved;
  moved.reserve_at_init(g.geometry());
  map::GridGeometry mg = g.geometry();
  mg.origin_x_m += 1.0f;
  ASSERT_EQ(moved.set_geometry(mg), Status::kOk);
  for (std::size_t k = 0; k < g.size(); ++k) moved.data()[k] = g.data()[k];
  ASSERT_EQ(cm.build(moved, c), Status::kOk);
  EXPECT_EQ(cm.last_build().update, Costmap::Update::kFull);
}

TEST(CostmapUpdate2, AWindowUpdateAllocatesNothing) {
  map::StateGrid g;
  std::mt19937 rng(5);
  random_room(rng, 300, 200, &g);
  Costmap cm(300, 200);
  InflationConfig c;
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  hal::alloc_guard::Scope s;
  for (int k = 0; k < 5; ++k) {
    g.at(100 + k, 100) = CellState::kOccupied;
    ASSERT_EQ(cm.build(g, c), Status::kOk);
    EXPECT_EQ(cm.last_build().update, Costmap::Update::kWindow);
  }
  EXPECT_EQ(s.allocations(), 0u);
}

// The window transform: cells farther than the cap + 1 from the window's inner edges get exactly
// the whole transform's values; the map's own edges follow border_blocked.
TEST(DistanceTransformWindow, InnerCellsMatchTheWholeTransform) {
  std::mt19937 rng(9);
  const int w = 90, h = 70;
  std::vector<std::uint8_t> blocked(w * h);
  std::bernoulli_distribution b(0.02);
  for (auto& v : blocked) v = b(rng) ? 1 : 0;
  map::GridGeometry geo;
  geo.width = w;
  geo.height = h;
  DistanceTransform dt(w, h);
  map::Grid<float> whole(geo);
  const float cap = 6.0f;
  for (bool border : {false, true}) {
    ASSERT_EQ(dt.squared(blocked.data(), geo, DistanceTo::kCellSquares, border, &whole, cap), Status::kOk);
    for (const DistanceTransform::Window win : {DistanceTransform::Window{0, 0, 40, 30}, DistanceTransform::Window{20, 15, 70, 60},
                                                DistanceTransform::Window{50, 40, 90, 70}}) {
      std::vector<float> out(static_cast<std::size_t>(win.width() * win.height()));
      ASSERT_EQ(dt.squared_window(blocked.data(), geo, win, DistanceTo::kCellSquares, border, out.data(), out.size(), cap),
                Status::kOk);
      const int m = static_cast<int>(cap) + 2;
      int checked = 0;
      for (int j = win.j0; j < win.j1; ++j) {
        for (int i = win.i0; i < win.i1; ++i) {
          const bool inner = (win.i0 == 0 || i >= win.i0 + m) && (win.i1 == w || i < win.i1 - m) &&
                             (win.j0 == 0 || j >= win.j0 + m) && (win.j1 == h || j < win.j1 - m);
          if (!inner) continue;
          ASSERT_EQ(out[static_cast<std::size_t>((j - win.j0) * win.width() + (i - win.i0))], whole.at(i, j))
              << i << "," << j << " border " << border;
          ++checked;
        }
      }
      EXPECT_GT(checked, 100);
    }
  }
  std::vector<float> small(10);
  EXPECT_EQ(dt.squared_window(blocked.data(), geo, DistanceTransform::Window{0, 0, 10, 10}, DistanceTo::kCellSquares, false,
                              small.data(), small.size()),
            Status::kInvalidArgument);
  EXPECT_EQ(dt.squared_window(blocked.data(), geo, DistanceTransform::Window{0, 0, 91, 10}, DistanceTo::kCellSquares, false,
                              small.data(), 1000),
            Status::kInvalidArgument);
}

}  // namespace
}  // namespace stereonav::plan
