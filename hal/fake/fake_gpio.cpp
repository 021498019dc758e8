#include "stereonav/hal/fake/fake_gpio.h"

namespace stereonav::hal {

bool FakeDigitalInput::read(bool* asserted) {
  ++reads_;
  if (!readable_) return false;
  *asserted = asserted_;
  return true;
}

bool FakeDigitalOutput::write(bool on) {
  if (!writable_) return false;
  ++writes_;
  level_ = on;
  return true;
}

}  // namespace stereonav::hal
