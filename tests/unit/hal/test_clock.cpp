// Clocks: the steady clock never goes back; the fake one moves only when told.
#include <gtest/gtest.h>

#include "stereonav/hal/clock.h"

namespace stereonav::hal {
namespace {

TEST(SteadyClock, IsMonotonic) {
  SteadyClock c;
  std::int64_t prev = c.now_ns();
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t now = c.now_ns();
    EXPECT_GE(now, prev);
    prev = now;
  }
  EXPECT_GT(prev, 0);
}

TEST(FakeClock, MovesOnlyWhenAdvanced) {
  FakeClock c(5);
  EXPECT_EQ(c.now_ns(), 5);
  c.advance_ns(1000);
  EXPECT_EQ(c.now_ns(), 1005);
  c.set_ns(42);
  const Clock& as_interface = c;
  EXPECT_EQ(as_interface.now_ns(), 42);
}

}  // namespace
}  // namespace stereonav::hal
