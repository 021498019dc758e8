// What the plain timing binaries (no Google Benchmark) share: a steady clock and the median.
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace stereonav::bench {

using Clock = std::chrono::steady_clock;

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

inline double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace stereonav::bench
