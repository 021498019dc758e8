#include "stereonav/hal/gpiod/gpiod_lines.h"

#include <gpiod.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace stereonav::hal {
namespace {

int request_flags(const GpioLineConfig& config) {
  int flags = config.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  switch (config.bias) {
    case GpioBias::kAsIs: break;
    case GpioBias::kPullUp: flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP; break;
    case GpioBias::kPullDown: flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN; break;
    case GpioBias::kDisabled: flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE; break;
  }
  return flags;
}

}  // namespace

void GpiodLine::fail(const GpioLineConfig& config, const char* what, int err) {
  std::snprintf(error_, sizeof(error_), "GPIO chip '%s' line %u: %s: %s", config.chip,
                config.offset, what, std::strerror(err));
}

bool GpiodLine::request(const GpioLineConfig& config, bool output, bool initial_on) {
  close();
  error_[0] = '\0';
  chip_ = gpiod_chip_open_lookup(config.chip);
  if (chip_ == nullptr) {
    fail(config, "cannot open the GPIO chip (no such /dev/gpiochip*, name or label?)", errno);
    return false;
  }
  gpiod_line* line = gpiod_chip_get_line(chip_, config.offset);
  if (line == nullptr) {
    fail(config, "no such line on this chip", errno);
    close();
    return false;
  }
  const int flags = request_flags(config);
  const int rc = output ? gpiod_line_request_output_flags(line, kGpioConsumer, flags, initial_on ? 1 : 0)
                        : gpiod_line_request_input_flags(line, kGpioConsumer, flags);
  if (rc != 0) {
    fail(config, output ? "cannot request the line as output (in use?)"
                        : "cannot request the line as input (in use?)",
         errno);
    close();
    return false;
  }
  line_ = line;
  return true;
}

void GpiodLine::close() {
  if (line_ != nullptr) gpiod_line_release(line_);
  line_ = nullptr;
  if (chip_ != nullptr) gpiod_chip_close(chip_);
  chip_ = nullptr;
}

bool GpiodDigitalInput::read(bool* asserted) {
  if (line() == nullptr) return false;
  const int v = gpiod_line_get_value(line());
  if (v < 0) return false;
  *asserted = v != 0;
  return true;
}

bool GpiodDigitalOutput::write(bool on) {
  if (line() == nullptr) return false;
  return gpiod_line_set_value(line(), on ? 1 : 0) == 0;
}

}  // namespace stereonav::hal
