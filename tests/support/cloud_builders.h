// Test-only helpers that build small clouds from explicit points (allocation is fine here).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "stereonav/algo/cloud/point_cloud.h"

namespace stereonav::test {

inline cloud::PointCloud cloud_of(const std::vector<Eigen::Vector3f>& pts, std::size_t capacity = 0) {
  cloud::PointCloud c(capacity == 0 ? (pts.empty() ? 1 : pts.size()) : capacity);
  for (const auto& p : pts) c.push_back(p.x(), p.y(), p.z());
  return c;
}

// A small deterministic generator for test scenes (splitmix64).
class TestRng {
 public:
  explicit TestRng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float uniform(float lo, float hi) { return lo + (hi - lo) * static_cast<float>(next() >> 40) / 16777216.0f; }

 private:
  std::uint64_t s_;
};

// n points uniformly on the rectangle [x0,x1]×[y0,y1] of the plane z = f(x, y) = z0 + sx*x + sy*y,
// with uniform noise of ±noise along z.
inline void add_plane(std::vector<Eigen::Vector3f>& out, TestRng& rng, std::size_t n, float x0, float x1,
                      float y0, float y1, float z0, float sx = 0.0f, float sy = 0.0f, float noise = 0.0f) {
  for (std::size_t i = 0; i < n; ++i) {
    const float x = rng.uniform(x0, x1), y = rng.uniform(y0, y1);
    out.emplace_back(x, y, z0 + sx * x + sy * y + rng.uniform(-noise, noise));
  }
}

// A vertical wall x = x_wall, y in [y0,y1], z in [z0,z1].
inline void add_wall(std::vector<Eigen::Vector3f>& out, TestRng& rng, std::size_t n, float x_wall, float y0,
                     float y1, float z0, float z1) {
  for (std::size_t i = 0; i < n; ++i) out.emplace_back(x_wall, rng.uniform(y0, y1), rng.uniform(z0, z1));
}

}  // namespace stereonav::test
