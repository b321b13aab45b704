#include "cairn/drivers/gpio/gpio_output_line.h"

#include <gpiod.h>

#include <cerrno>
#include <stdexcept>
#include <utility>

#include "../transport/poll_wait.h"

namespace cairn::drivers {

GpioOutputLine::GpioOutputLine(GpioOutputLineOptions options)
    : options_(std::move(options)), handle_(open_gpio_line(options_.chip, options_.line)) {
  int flags = 0;
  if (options_.active_low) flags |= GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW;
  if (options_.open_drain) flags |= GPIOD_LINE_REQUEST_FLAG_OPEN_DRAIN;
  if (::gpiod_line_request_output_flags(handle_.line, options_.consumer.c_str(), flags,
                                        options_.initial_value ? 1 : 0) != 0) {
    throw std::runtime_error(detail::errno_message(
        gpio_line_label(options_.chip, options_.line) + ": cannot request as output (line busy?)", errno));
  }
  value_ = options_.initial_value;
}

Result<void> GpioOutputLine::set(bool on) {
  if (::gpiod_line_set_value(handle_.line, on ? 1 : 0) != 0) {
    return Error{detail::errno_message(gpio_line_label(options_.chip, options_.line) + ": set value", errno)};
  }
  value_ = on;
  return {};
}

}  // namespace cairn::drivers
