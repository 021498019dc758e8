// The control loop's period as it happened (summary.json `loop`): the wall-clock time between
// consecutive cycle starts in fixed bins of 0.05 ms up to 2 s (longer ones in the last bin, the
// maximum exact), sized at init; add() neither allocates nor blocks.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace stereonav::app {

// Also the run's stage durations and latency (run/stage_stats.h), with finer bins.
class PeriodStats {
 public:
  static constexpr std::int64_t kBinNs = 50000;     // 0.05 ms
  static constexpr std::size_t kBins = 40000;       // up to 2 s
  void init(std::int64_t bin_ns = kBinNs, std::size_t bins = kBins) {
    bin_ns_ = bin_ns;
    bins_.assign(bins, 0);
  }
  void add(std::int64_t period_ns) {
    if (bins_.empty() || period_ns < 0) return;
    const std::size_t b = std::min<std::size_t>(static_cast<std::size_t>(period_ns / bin_ns_), bins_.size() - 1);
    ++bins_[b];
    ++count_;
    max_ns_ = std::max(max_ns_, period_ns);
  }
  std::uint64_t count() const { return count_; }
  double max_ms() const { return static_cast<double>(max_ns_) * 1e-6; }
  // The q-quantile (0..1) in ms: the upper edge of its bin (an over-estimate by < one bin).
  double quantile_ms(double q) const {
    if (count_ == 0) return 0.0;
    const std::uint64_t want = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(q * static_cast<double>(count_) + 0.999999));
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < bins_.size(); ++b) {
      seen += bins_[b];
      if (seen < want) continue;
      if (b + 1 == bins_.size()) return max_ms();  // the overflow bin: what is known is the maximum
      return std::min(static_cast<double>(static_cast<std::int64_t>(b + 1) * bin_ns_), static_cast<double>(max_ns_)) * 1e-6;
    }
    return max_ms();
  }

 private:
  std::int64_t bin_ns_ = kBinNs;
  std::vector<std::uint32_t> bins_;
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace stereonav::app
