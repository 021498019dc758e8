// Time as an injected dependency: everything that waits, times out or measures takes a Clock,
// so tests drive time exactly with FakeClock instead of sleeping.
#pragma once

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

}  // namespace stereonav::hal
