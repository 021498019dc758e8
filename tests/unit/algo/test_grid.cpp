// Grid's geometry changes that cannot fail (the rolling map's recentre, the costmap's reset).
#include <gtest/gtest.h>

#include <cstdint>

#include "stereonav/algo/map/grid.h"

namespace stereonav::map {
namespace {

GridGeometry four_by_three() {
  GridGeometry g;
  g.width = 4;
  g.height = 3;
  g.resolution_m = 0.5f;
  return g;
}

TEST(Grid, SetOriginMovesTheGridAndKeepsItsCells) {
  Grid<std::int8_t> g(four_by_three());
  for (std::size_t k = 0; k < g.size(); ++k) g.data()[k] = static_cast<std::int8_t>(k);
  g.set_origin(1.5f, -2.0f);
  EXPECT_EQ(g.geometry().origin_x_m, 1.5f);
  EXPECT_EQ(g.geometry().origin_y_m, -2.0f);
  EXPECT_EQ(g.width(), 4);
  EXPECT_EQ(g.height(), 3);
  EXPECT_EQ(g.geometry().resolution_m, 0.5f);
  ASSERT_EQ(g.size(), 12u);
  for (std::size_t k = 0; k < g.size(); ++k) EXPECT_EQ(g.data()[k], static_cast<std::int8_t>(k));
}

TEST(Grid, ClearGeometryLeavesNoCellsAndKeepsTheStorage) {
  Grid<std::int8_t> g(four_by_three());
  g.clear_geometry();
  EXPECT_EQ(g.size(), 0u);
  EXPECT_EQ(g.width(), 0);
  EXPECT_EQ(g.height(), 0);
  EXPECT_EQ(g.set_geometry(four_by_three()), Status::kOk);  // the cells reserved at init are still there
  EXPECT_EQ(g.size(), 12u);
}

}  // namespace
}  // namespace stereonav::map
