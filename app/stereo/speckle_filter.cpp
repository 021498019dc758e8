// The speckle filter (speckle_filter.h): per row, the runs of valid pixels whose horizontal
// neighbours are within max_diff; each run joined to the runs above it that touch it within
// max_diff; then every run of a blob of at most max_size pixels cleared.
#include "stereonav/stereo/speckle_filter.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace stereonav::stereo {

void SpeckleFilter::init(int width, int height) {
  if (width < 1 || height < 1 || width > 32767 || height > 32767) {
    throw std::invalid_argument("speckle filter: image " + std::to_string(width) + "x" + std::to_string(height) +
                                " outside 1..32767 per side");
  }
  width_ = width;
  height_ = height;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  parent_.assign(n, 0);
  size_.assign(n, 0);
  x0_.assign(n, 0);
  x1_.assign(n, 0);
  row_runs_.assign(static_cast<std::size_t>(height) + 1, 0);
  ids_[0].assign(static_cast<std::size_t>(width), -1);
  ids_[1].assign(static_cast<std::size_t>(width), -1);
}

int SpeckleFilter::find(int run) {
  while (parent_[static_cast<std::size_t>(run)] != run) {  // path halving
    const int up = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(run)])];
    parent_[static_cast<std::size_t>(run)] = up;
    run = up;
  }
  return run;
}

void SpeckleFilter::join(int a, int b) {
  a = find(a);
  b = find(b);
  if (a == b) return;
  if (size_[static_cast<std::size_t>(a)] < size_[static_cast<std::size_t>(b)]) std::swap(a, b);
  parent_[static_cast<std::size_t>(b)] = a;
  size_[static_cast<std::size_t>(a)] += size_[static_cast<std::size_t>(b)];
}

long long SpeckleFilter::apply(std::int16_t* image, std::size_t stride, std::int16_t new_value, int max_size,
                               int max_diff) {
  const int w = width_, h = height_;
  int runs = 0;
  for (int y = 0; y < h; ++y) {
    const std::int16_t* d = image + static_cast<std::size_t>(y) * stride;
    std::int32_t* id = ids_[y & 1].data();
    row_runs_[static_cast<std::size_t>(y)] = runs;
    // The row's runs.
    int x = 0;
    while (x < w) {
      if (d[x] == new_value) {
        id[x++] = -1;
        continue;
      }
      const int start = x;
      id[x] = runs;
      for (++x; x < w && d[x] != new_value && std::abs(d[x] - d[x - 1]) <= max_diff; ++x) id[x] = runs;
      const std::size_t r = static_cast<std::size_t>(runs++);
      parent_[r] = static_cast<std::int32_t>(r);
      size_[r] = x - start;
      x0_[r] = static_cast<std::uint16_t>(start);
      x1_[r] = static_cast<std::uint16_t>(x);
    }
    if (y == 0) continue;
    // Joined to the row above wherever a column's two pixels are within max_diff.
    const std::int16_t* u = d - stride;
    const std::int32_t* up = ids_[(y & 1) ^ 1].data();
    int last_a = -1, last_b = -1;
    for (x = 0; x < w; ++x) {
      const int a = id[x], b = up[x];
      if (a < 0 || b < 0 || (a == last_a && b == last_b) || std::abs(d[x] - u[x]) > max_diff) continue;
      join(a, b);
      last_a = a;
      last_b = b;
    }
  }
  row_runs_[static_cast<std::size_t>(h)] = runs;
  long long cleared = 0;
  for (int y = 0; y < h; ++y) {
    std::int16_t* d = image + static_cast<std::size_t>(y) * stride;
    for (int r = row_runs_[static_cast<std::size_t>(y)]; r < row_runs_[static_cast<std::size_t>(y) + 1]; ++r) {
      if (size_[static_cast<std::size_t>(find(r))] > max_size) continue;
      const std::size_t r0 = x0_[static_cast<std::size_t>(r)], r1 = x1_[static_cast<std::size_t>(r)];
      for (std::size_t i = r0; i < r1; ++i) d[i] = new_value;
      cleared += static_cast<long long>(r1 - r0);
    }
  }
  return cleared;
}

}  // namespace stereonav::stereo
