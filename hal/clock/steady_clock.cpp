#include <time.h>

#include "stereonav/hal/clock.h"

namespace stereonav::hal {

std::int64_t SteadyClock::now_ns() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

}  // namespace stereonav::hal
