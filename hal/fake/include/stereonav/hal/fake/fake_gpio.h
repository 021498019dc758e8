// Fake digital lines for tests (the kernel here has no GPIO simulator): an e-stop input whose level
// the test sets, and an output that records what was written. Failures are injectable.
#pragma once

#include <cstdint>

#include "stereonav/hal/gpio.h"

namespace stereonav::hal {

class FakeDigitalInput final : public DigitalInput {
 public:
  explicit FakeDigitalInput(bool asserted = false) : asserted_(asserted) {}
  // Reports the set level; returns false (line unreadable) while set_readable(false).
  bool read(bool* asserted) override;
  void set(bool asserted) { asserted_ = asserted; }
  void set_readable(bool readable) { readable_ = readable; }
  std::uint64_t reads() const { return reads_; }

 private:
  bool asserted_;
  bool readable_ = true;
  std::uint64_t reads_ = 0;
};

class FakeDigitalOutput final : public DigitalOutput {
 public:
  // Records the level; returns false (and keeps the old level) while set_writable(false).
  bool write(bool on) override;
  bool level() const { return level_; }
  std::uint64_t writes() const { return writes_; }
  void set_writable(bool writable) { writable_ = writable; }

 private:
  bool level_ = false;
  bool writable_ = true;
  std::uint64_t writes_ = 0;
};

}  // namespace stereonav::hal
