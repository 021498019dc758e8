// Time as an injected dependency: everything that waits, times out or measures takes a Clock,
// so tests drive time exactly with FakeClock instead of sleeping.
#pragma once

#include <csignal>
#include <cstdint>

namespace stereonav::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  // Monotonic nanoseconds since an arbitrary epoch. Never goes backwards; never blocks.
  virtual std::int64_t now_ns() const = 0;
};

// CLOCK_MONOTONIC.
class SteadyClock final : public Clock {
 public:
  std::int64_t now_ns() const override;
};

// A clock that moves only when told to.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(std::int64_t start_ns = 0) : now_(start_ns) {}
  std::int64_t now_ns() const override { return now_; }
  void advance_ns(std::int64_t dt) { now_ += dt; }
  void set_ns(std::int64_t t) { now_ = t; }

 private:
  std::int64_t now_;
};

// Waits to an absolute time on a clock: the one seam for every fixed-rate or due-time wait (the run
// loop's schedule, the paced simulator, the replay camera), so tests pass time instantly.
class Waiter {
 public:
  virtual ~Waiter() = default;
  // Returns at deadline_ns (on the clock the waiter belongs to) or later; returns early only when
  // a stop flag it was given is set while it waits.
  virtual void wait_until_ns(std::int64_t deadline_ns) = 0;
};

// Sleeps on CLOCK_MONOTONIC (the clock SteadyClock reads) to absolute deadlines, so periods do not
// drift. A signal restarts the sleep unless `stop` (set by the signal handler) is non-zero.
class SleepWaiter final : public Waiter {
 public:
  explicit SleepWaiter(const volatile std::sig_atomic_t* stop = nullptr) : stop_(stop) {}
  void wait_until_ns(std::int64_t deadline_ns) override;

 private:
  const volatile std::sig_atomic_t* stop_;
};

// Advances a FakeClock to the deadline: time passes instantly.
class FakeClockWaiter final : public Waiter {
 public:
  explicit FakeClockWaiter(FakeClock& clock) : clock_(clock) {}
  void wait_until_ns(std::int64_t deadline_ns) override {
    if (deadline_ns > clock_.now_ns()) clock_.set_ns(deadline_ns);
  }

 private:
  FakeClock& clock_;
};

}  // namespace stereonav::hal
