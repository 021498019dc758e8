// Prometheus text exposition format 0.0.4 (HELP, TYPE, samples), as node_exporter's textfile
// collector reads it (a *.prom file in its --collector.textfile.directory).
#include "run/metrics_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

namespace stereonav::app {

void MetricsFile::init(const std::string& path) {
  path_ = path;
  tmp_ = path.empty() ? std::string() : path + ".tmp";
}

bool MetricsFile::write(const char* const* state_names, std::size_t states, std::size_t current_state,
                        const Metric* metrics, std::size_t n) {
  if (path_.empty()) return true;
  std::size_t used = 0;
  auto put = [&](const char* fmt, auto... args) {
    if (used >= sizeof buf_) return;
    const int k = std::snprintf(buf_ + used, sizeof buf_ - used, fmt, args...);
    used = k < 0 ? sizeof buf_ : used + static_cast<std::size_t>(k);
  };
  put("%s", "# HELP stereonav_state The run's state (1 for the current one).\n# TYPE stereonav_state gauge\n");
  for (std::size_t s = 0; s < states; ++s) put("stereonav_state{state=\"%s\"} %d\n", state_names[s], s == current_state ? 1 : 0);
  for (std::size_t i = 0; i < n; ++i) {
    put("# HELP %s %s\n# TYPE %s %s\n%s %.17g\n", metrics[i].name, metrics[i].help, metrics[i].name, metrics[i].type,
        metrics[i].name, metrics[i].value);
  }
  if (used >= sizeof buf_) {
    ++failures_;  // never a truncated file: the last complete one stays
    return false;
  }
  const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    ++failures_;
    return false;
  }
  std::size_t done = 0;
  while (done < used) {
    const ssize_t w = ::write(fd, buf_ + done, used - done);
    if (w <= 0) break;
    done += static_cast<std::size_t>(w);
  }
  const bool ok = ::close(fd) == 0 && done == used && ::rename(tmp_.c_str(), path_.c_str()) == 0;
  if (!ok) {
    ::unlink(tmp_.c_str());
    ++failures_;
  }
  return ok;
}

}  // namespace stereonav::app
