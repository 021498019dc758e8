// Reference 8-connected Dijkstra (std containers, test only): the optimum the planner is held to.
#pragma once

#include <cmath>
#include <functional>
#include <queue>
#include <vector>

#include "stereonav/algo/plan/costmap.h"

namespace stereonav::test {

struct ReferenceResult {
  std::vector<double> dist_m;  // per cell, metres along 8-connected moves; +inf unreachable
};

// Pure-length shortest distances from (si,sj) over traversable cells, no corner cutting (the same
// move rule as the planner), computed with an independent implementation.
inline ReferenceResult reference_dijkstra(const plan::Costmap& cm, int si, int sj) {
  const map::GridGeometry& g = cm.geometry();
  ReferenceResult r;
  r.dist_m.assign(g.cell_count(), INFINITY);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  r.dist_m[g.index(si, sj)] = 0.0;
  q.push({0.0, static_cast<int>(g.index(si, sj))});
  while (!q.empty()) {
    auto [d, c] = q.top();
    q.pop();
    if (d > r.dist_m[static_cast<std::size_t>(c)]) continue;
    const int i = c % g.width, j = c / g.width;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0) continue;
        const int ni = i + di, nj = j + dj;
        if (!cm.traversable(ni, nj)) continue;
        if (di != 0 && dj != 0 && (!cm.traversable(i + di, j) || !cm.traversable(i, j + dj))) continue;
        const double nd = d + g.resolution_m * (di != 0 && dj != 0 ? std::sqrt(2.0) : 1.0);
        const std::size_t n = g.index(ni, nj);
        if (nd < r.dist_m[n]) {
          r.dist_m[n] = nd;
          q.push({nd, static_cast<int>(n)});
        }
      }
    }
  }
  return r;
}

}  // namespace stereonav::test
