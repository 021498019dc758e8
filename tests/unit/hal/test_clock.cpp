// Clocks: the steady clock never goes back; the fake one moves only when told.
#include <gtest/gtest.h>

#include <pthread.h>

#include <atomic>
#include <csignal>
#include <thread>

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

TEST(SleepWaiter, ReturnsNoEarlierThanItsAbsoluteDeadline) {
  SteadyClock c;
  SleepWaiter w;
  const std::int64_t deadline = c.now_ns() + 2000000;
  w.wait_until_ns(deadline);
  EXPECT_GE(c.now_ns(), deadline);
  // A deadline already passed returns (were it read as a far-future time, ctest's timeout would end
  // the test): no time bound is asserted, these machines are shared.
  w.wait_until_ns(c.now_ns() - 1000000000);
}

volatile std::sig_atomic_t g_flag = 0;
extern "C" void set_flag(int) { g_flag = 1; }

TEST(SleepWaiter, AStopFlagSetBySignalEndsTheSleep) {
  struct sigaction sa{};
  sa.sa_handler = set_flag;
  struct sigaction old{};
  ASSERT_EQ(sigaction(SIGUSR1, &sa, &old), 0);
  g_flag = 0;
  SteadyClock c;
  SleepWaiter w(&g_flag);
  const pthread_t self = pthread_self();
  std::atomic<bool> done{false};
  // Signal the sleeping thread until it has returned: a one-hour wait that ends only by the flag.
  std::thread t([&] {
    while (!done.load()) {
      pthread_kill(self, SIGUSR1);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  const std::int64_t deadline = c.now_ns() + 3600LL * 1000000000LL;
  w.wait_until_ns(deadline);
  done = true;
  t.join();
  sigaction(SIGUSR1, &old, nullptr);
  EXPECT_EQ(g_flag, 1);  // returned, an hour early, because the flag was set
}

TEST(FakeClockWaiter, MovesItsClockToTheDeadlineAndNeverBack) {
  FakeClock c(100);
  FakeClockWaiter w(c);
  w.wait_until_ns(250);
  EXPECT_EQ(c.now_ns(), 250);
  w.wait_until_ns(200);
  EXPECT_EQ(c.now_ns(), 250);
}

}  // namespace
}  // namespace stereonav::hal
