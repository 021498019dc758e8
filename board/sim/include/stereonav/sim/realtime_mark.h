// CLOCK_REALTIME in seconds, for the marks the simulator prints on a real bus (HIL) so that a
// candump log (gettimeofday stamps) can be judged against them (docs/hil.md). Logging only:
// nothing is timed by it (time is the injected hal::Clock).
#pragma once

#include <time.h>

namespace stereonav::sim {

inline double realtime_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace stereonav::sim
