// Per-stage timings of the core pipeline on the injected clock, and the median the commands
// report (`stereonav process`, `stereonav stereo`, tests/bench/gpu's stereonav_gpu_bench).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "out/json_writer.h"
#include "stereonav/algo/pipeline/core_pipeline.h"
#include "stereonav/hal/clock.h"

namespace stereonav {

// Stage durations of one frame, measured with the injected clock.
class ClockStageTimer final : public pipeline::StageTimer {
 public:
  static constexpr std::size_t kStages = static_cast<std::size_t>(pipeline::Stage::kCount);

  explicit ClockStageTimer(const hal::Clock& c) : clock_(c) {}
  void reset() { ns_.fill(0); }
  void stage_begin(pipeline::Stage s) override { start_[static_cast<std::size_t>(s)] = clock_.now_ns(); }
  void stage_end(pipeline::Stage s) override {
    const auto i = static_cast<std::size_t>(s);
    ns_[i] += clock_.now_ns() - start_[i];
  }
  std::int64_t ns(pipeline::Stage s) const { return ns_[static_cast<std::size_t>(s)]; }

 private:
  const hal::Clock& clock_;
  std::array<std::int64_t, kStages> start_{};
  std::array<std::int64_t, kStages> ns_{};
};

// Median of nanosecond durations, in milliseconds (the mean of the middle two for an even count).
inline double median_ms(std::vector<std::int64_t> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  const double mid = (n % 2 == 1) ? static_cast<double>(v[n / 2])
                                  : 0.5 * (static_cast<double>(v[n / 2 - 1]) + static_cast<double>(v[n / 2]));
  return mid / 1.0e6;
}

// `key: {p50, p99, max}` of nanosecond durations in milliseconds (nearest rank; nulls when empty):
// the commands' `stages_ms` (process, stereo), as summary.json's `timings_ms` gives each stage.
inline void write_spread_ms(app::JsonWriter& w, const char* key, std::vector<std::int64_t> ns) {
  w.begin_object(key);
  if (ns.empty()) {
    w.null("p50");
    w.null("p99");
    w.null("max");
  } else {
    std::sort(ns.begin(), ns.end());
    auto rank = [&](double q) {
      const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(ns.size())));
      return static_cast<double>(ns[std::min(i == 0 ? 0 : i - 1, ns.size() - 1)]) / 1e6;
    };
    w.value("p50", rank(0.50));
    w.value("p99", rank(0.99));
    w.value("max", static_cast<double>(ns.back()) / 1e6);
  }
  w.end_object();
}

}  // namespace stereonav
