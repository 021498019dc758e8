// hal::DigitalInput / DigitalOutput on one GPIO line each through libgpiod 1.6 (the character
// device /dev/gpiochipN): the e-stop input and the status LED. The active level is applied by the
// kernel (GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW), so read()/write() see logical levels. Lines are
// requested with the consumer name "stereonav" (shown by `gpioinfo`).
#pragma once

#include "stereonav/hal/gpio.h"

struct gpiod_chip;
struct gpiod_line;

namespace stereonav::hal {

enum class GpioBias { kAsIs, kPullUp, kPullDown, kDisabled };

// One line as the board file describes it.
struct GpioLineConfig {
  const char* chip = "gpiochip0";  // name ("gpiochip0"), number ("0"), path or label, as gpiod_chip_open_lookup
  unsigned offset = 0;             // line offset on that chip
  bool active_low = false;         // asserted / on = electrically low
  GpioBias bias = GpioBias::kAsIs;
};

inline constexpr const char* kGpioConsumer = "stereonav";

// The line-holding part both directions share: owns the chip handle and the requested line.
class GpiodLine {
 public:
  GpiodLine() = default;
  ~GpiodLine() { close(); }
  GpiodLine(const GpiodLine&) = delete;
  GpiodLine& operator=(const GpiodLine&) = delete;

  void close();
  bool is_open() const { return line_ != nullptr; }
  const char* error() const { return error_; }  // last open failure, "" when none

 protected:
  // Opens the chip and requests the line; false with a message naming chip, line and cause.
  bool request(const GpioLineConfig& config, bool output, bool initial_on);
  gpiod_line* line() const { return line_; }
  void fail(const GpioLineConfig& config, const char* what, int err);

 private:
  gpiod_chip* chip_ = nullptr;
  gpiod_line* line_ = nullptr;
  char error_[192] = {};
};

class GpiodDigitalInput final : public DigitalInput, public GpiodLine {
 public:
  bool open(const GpioLineConfig& config) { return request(config, false, false); }
  // false when the line is not open or the read fails (the caller treats that as asserted).
  bool read(bool* asserted) override;
};

class GpiodDigitalOutput final : public DigitalOutput, public GpiodLine {
 public:
  bool open(const GpioLineConfig& config, bool initial_on = false) {
    return request(config, true, initial_on);
  }
  bool write(bool on) override;
};

}  // namespace stereonav::hal
