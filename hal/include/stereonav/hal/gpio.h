// Digital I/O lines: the e-stop input and the status LED. libgpiod on the robot, a fake in tests.
#pragma once

namespace stereonav::hal {

class DigitalInput {
 public:
  virtual ~DigitalInput() = default;
  // Reads the line's logical level (active level applied: true = asserted). Returns false when the
  // line cannot be read; callers treat that as asserted for an e-stop (stop when in doubt).
  virtual bool read(bool* asserted) = 0;
};

class DigitalOutput {
 public:
  virtual ~DigitalOutput() = default;
  // Sets the line's logical level (true = on). Returns false when it cannot be written.
  virtual bool write(bool on) = 0;
};

}  // namespace stereonav::hal
