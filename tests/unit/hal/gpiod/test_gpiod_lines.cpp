// The libgpiod backend on a machine without a GPIO chip: opening fails with a message naming chip,
// line and cause, and an unopened line reads as "cannot read" (the e-stop caller then stops).
// The e-stop/LED logic itself is tested behind the HAL interface with the fakes.
#include <gtest/gtest.h>

#include <string>

#include "stereonav/hal/gpiod/gpiod_lines.h"

namespace stereonav::hal {
namespace {

TEST(GpiodDigitalInput, MissingChipFailsNamingChipAndLine) {
  GpiodDigitalInput in;
  GpioLineConfig cfg;
  cfg.chip = "stereonav-no-such-chip";
  cfg.offset = 17;
  cfg.active_low = true;
  EXPECT_FALSE(in.open(cfg));
  EXPECT_FALSE(in.is_open());
  const std::string msg = in.error();
  EXPECT_NE(msg.find("'stereonav-no-such-chip'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 17"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot open the GPIO chip"), std::string::npos) << msg;
}

TEST(GpiodDigitalInput, UnopenedLineCannotBeReadSoTheCallerStops) {
  GpiodDigitalInput in;
  bool asserted = false;
  EXPECT_FALSE(in.read(&asserted));
}

TEST(GpiodDigitalOutput, MissingChipFailsAndWritesFail) {
  GpiodDigitalOutput led;
  GpioLineConfig cfg;
  cfg.chip = "/dev/stereonav-no-gpiochip";
  cfg.offset = 3;
  EXPECT_FALSE(led.open(cfg, true));
  EXPECT_NE(std::string(led.error()).find("'/dev/stereonav-no-gpiochip' line 3"), std::string::npos)
      << led.error();
  EXPECT_FALSE(led.write(true));
}

}  // namespace
}  // namespace stereonav::hal
