// The side-by-side benchmarks' timer (bench_vs_pcl, bench_disparity_vs_pcl): a warm-up call, then
// the median of `repeat` timed calls and the heap allocations of the last one.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <vector>

#include "stereonav/hal/alloc_guard.h"

namespace stereonav::bench {

struct Timing {
  double median_ms = 0;
  std::uint64_t allocations_per_run = 0;  // on the last run
};

inline Timing time_it(int repeat, const std::function<void()>& fn) {
  fn();  // warm-up: first touch of buffers
  std::vector<double> ms;
  std::uint64_t allocs = 0;
  for (int i = 0; i < repeat; ++i) {
    hal::alloc_guard::Scope guard;
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const auto t1 = std::chrono::steady_clock::now();
    allocs = guard.allocations();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return Timing{ms[ms.size() / 2], allocs};
}

}  // namespace stereonav::bench
