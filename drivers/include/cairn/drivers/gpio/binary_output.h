#pragma once
// Something that can be switched on or off: a GPIO output line, or a fake in tests. Lets pure
// controllers (StatusBeacon) drive hardware without knowing about libgpiod.

#include "cairn/core/result.h"

namespace cairn::drivers {

class BinaryOutput {
 public:
  virtual ~BinaryOutput() = default;
  // Sets the logical level. Hot path: never throws; an Error says why the write failed.
  virtual Result<void> set(bool on) = 0;
};

}  // namespace cairn::drivers
