// The run's counters as a Prometheus node_exporter textfile (run.metrics_file): written every
// run.counters_period_s to FILE.tmp, then renamed over FILE, so the collector never reads half a
// file. Paths fixed at init; write() formats into a fixed buffer and allocates nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace stereonav::app {

struct Metric {
  const char* name;  // "stereonav_cycles_total"
  const char* help;
  const char* type;  // "counter" | "gauge"
  double value;
};

class MetricsFile {
 public:
  static constexpr std::size_t kMaxBytes = 16384;
  void init(const std::string& path);  // "" = off
  bool enabled() const { return !path_.empty(); }
  // One gauge per state name (`stereonav_state{state="RUNNING"} 1`, the others 0), then `metrics`.
  // False when the file could not be written (counted in failures(); the run goes on).
  bool write(const char* const* state_names, std::size_t states, std::size_t current_state, const Metric* metrics,
             std::size_t n);
  std::uint64_t failures() const { return failures_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_;
  char buf_[kMaxBytes] = {};
  std::uint64_t failures_ = 0;
};

}  // namespace stereonav::app
