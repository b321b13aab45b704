#pragma once
// One GPIO line requested as an output through libgpiod 1.6 (gpiod_line_request_output_flags), e.g.
// a status beacon or a relay. Values are logical: with active_low, set(true) drives the pin low.
//
// Threading: one thread calls set(). Construction throws std::runtime_error naming chip and line
// ("GPIO gpiochip0 line 5: cannot open chip: No such file or directory", line busy, ...); set() never
// throws. The line is released (and keeps its last level, as the kernel leaves it) on destruction.

#include <cstdint>
#include <string>

#include "cairn/core/result.h"
#include "cairn/drivers/gpio/binary_output.h"
#include "cairn/drivers/gpio/gpio_chip.h"

namespace cairn::drivers {

struct GpioOutputLineOptions {
  std::string chip = "gpiochip0";   // name, path, label or number (gpiod_chip_open_lookup)
  std::uint32_t line = 0;           // line offset on the chip
  bool active_low = false;          // GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW
  bool open_drain = false;          // GPIOD_LINE_REQUEST_FLAG_OPEN_DRAIN
  bool initial_value = false;       // logical level driven as soon as the line is requested
  std::string consumer = "cairnd";
};

class GpioOutputLine final : public BinaryOutput {
 public:
  explicit GpioOutputLine(GpioOutputLineOptions options);

  Result<void> set(bool on) override;
  bool last_value() const { return value_; }  // the last level successfully written
  const GpioOutputLineOptions& options() const { return options_; }

 private:
  GpioOutputLineOptions options_;
  GpioLineHandle handle_;
  bool value_ = false;
};

}  // namespace cairn::drivers
