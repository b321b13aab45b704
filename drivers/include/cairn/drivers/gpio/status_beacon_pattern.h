#pragma once
// What the robot's status beacon shows for each autonomy mode, as a pure function of the time since the
// mode was entered, and a small driver that writes the pattern to a BinaryOutput (a GPIO line).
//
//   teleop       steady on
//   autonomous   slow blink: 1 Hz, 500 ms on / 500 ms off
//   estop        fast blink: 5 Hz, 100 ms on / 100 ms off
//   fault        double flash each second: on 0–100 ms and 200–300 ms
//
// Every pattern starts "on" when the mode is entered, so a mode change is visible immediately.

#include <array>
#include <cstddef>
#include <cstdint>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/gpio/binary_output.h"

namespace cairn::drivers {

enum class AutonomyMode : std::uint8_t { kTeleop, kAutonomous, kEstop, kFault };

const char* to_string(AutonomyMode mode);

struct BeaconInterval {
  Duration begin;  // on from begin (inclusive) ...
  Duration end;    // ... to end (exclusive), within one period
};

struct BeaconPattern {
  Duration period;
  std::array<BeaconInterval, 2> on{};
  std::size_t on_count = 0;
};

BeaconPattern beacon_pattern(AutonomyMode mode);

// True when the beacon is lit `since_mode_start` after entering `mode` (negative times count as 0).
bool beacon_on(AutonomyMode mode, Duration since_mode_start);

// Drives `output` with the pattern of the current mode. update() writes only when the level changes
// (and on the first call), so calling it every control cycle costs no syscalls in between.
// Single-threaded.
class StatusBeacon {
 public:
  StatusBeacon(BinaryOutput& output, AutonomyMode mode, Time now);

  void set_mode(AutonomyMode mode, Time now);  // restarts the pattern when the mode changes
  Result<void> update(Time now);

  AutonomyMode mode() const { return mode_; }
  std::uint64_t write_failures() const { return write_failures_; }

 private:
  BinaryOutput& output_;
  AutonomyMode mode_;
  Time mode_start_;
  bool written_ = false;
  bool level_ = false;
  std::uint64_t write_failures_ = 0;
};

}  // namespace cairn::drivers
