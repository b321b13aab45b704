#pragma once
// Opening one line of a GPIO chip with libgpiod 1.6 (protocols.md §7.1). The chip is found with
// gpiod_chip_open_lookup, so "gpiochip0", "/dev/gpiochip0", a chip label or "0" all work. Shared by
// GpioLineEventReader and GpioOutputLine; the libgpiod types stay opaque to callers.

#include <cstdint>
#include <memory>
#include <string>

struct gpiod_chip;
struct gpiod_line;

namespace cairn::drivers {

struct GpioChipCloser {
  void operator()(gpiod_chip* chip) const noexcept;  // gpiod_chip_close (also releases its lines)
};
using GpioChipHandle = std::unique_ptr<gpiod_chip, GpioChipCloser>;

struct GpioLineHandle {
  GpioChipHandle chip;
  gpiod_line* line = nullptr;  // owned by the chip
};

// "GPIO gpiochip0 line 17": the prefix of every GPIO error message.
std::string gpio_line_label(const std::string& chip, std::uint32_t line);

// Throws std::runtime_error "GPIO <chip> line <n>: cannot open chip: <strerror>" when the chip does not
// exist or is not accessible, and "...: no such line (chip has N lines)" for an offset past the end.
GpioLineHandle open_gpio_line(const std::string& chip, std::uint32_t line);

}  // namespace cairn::drivers
