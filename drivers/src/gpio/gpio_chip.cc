#include "cairn/drivers/gpio/gpio_chip.h"

#include <gpiod.h>

#include <cerrno>
#include <stdexcept>

#include "../transport/poll_wait.h"

namespace cairn::drivers {

void GpioChipCloser::operator()(gpiod_chip* chip) const noexcept {
  if (chip != nullptr) ::gpiod_chip_close(chip);
}

std::string gpio_line_label(const std::string& chip, std::uint32_t line) {
  return "GPIO " + chip + " line " + std::to_string(line);
}

GpioLineHandle open_gpio_line(const std::string& chip, std::uint32_t line) {
  const std::string label = gpio_line_label(chip, line);
  errno = 0;
  GpioLineHandle handle;
  handle.chip.reset(::gpiod_chip_open_lookup(chip.c_str()));
  if (!handle.chip) {
    // gpiod_chip_open_lookup leaves ENOENT when no path, name, label or number matched.
    throw std::runtime_error(detail::errno_message(label + ": cannot open chip", errno != 0 ? errno : ENOENT));
  }
  const unsigned int lines = ::gpiod_chip_num_lines(handle.chip.get());
  if (line >= lines) {
    throw std::runtime_error(label + ": no such line (chip " + ::gpiod_chip_name(handle.chip.get()) + " has " +
                             std::to_string(lines) + " lines)");
  }
  handle.line = ::gpiod_chip_get_line(handle.chip.get(), line);
  if (handle.line == nullptr) throw std::runtime_error(detail::errno_message(label + ": cannot get line", errno));
  return handle;
}

}  // namespace cairn::drivers
