#pragma once
// A hardware e-stop button on a GPIO input, bound to the motor-command path
// (MotorCommandLimiter::set_estop). Edges come from a GpioLineEventReader requested for both edges
// *without* ACTIVE_LOW, so directions are physical; `active_low` says which level means "pressed"
// (the usual normally-closed button pulled up: pressed = low).
//
// Debounce is asymmetric, because stopping must never wait:
//  * pressing takes effect on the edge itself (set_estop(true) immediately; MotorCommandLimiter then
//    forces zero on its next step(), i.e. within one control cycle, even for a press shorter than
//    a cycle);
//  * releasing takes effect only after the input has stayed released for `debounce` without another
//    press edge; contact bounce while releasing therefore keeps the robot stopped. update(now) (called
//    every control cycle or reader timeout) completes a release when no further edge arrives.
// After a release the limiter still needs a setpoint newer than the release before the tracks move.
//
// Starts active (fail-safe: the state of the line is unknown) unless start_active is false; feed
// on_level() with the line's value at start-up so a released button can release after `debounce`.
// Single-threaded (the GPIO reader thread); the limiter's set_estop is thread-safe.

#include <cstdint>

#include "cairn/core/measurements.h"
#include "cairn/core/time.h"
#include "cairn/drivers/can/track_motor_command.h"

namespace cairn::drivers {

struct EstopInputOptions {
  std::uint32_t line = 0;                             // edges of other lines are ignored (counted)
  bool active_low = true;                             // pressed = physical low level
  Duration debounce = Duration::milliseconds(20);     // release must be stable this long (≥ 0)
  bool start_active = true;                           // e-stop asserted until the line reads released
};

struct EstopInputCounts {
  std::uint64_t presses = 0;        // transitions released → pressed (each set_estop(true))
  std::uint64_t releases = 0;       // debounced releases (each set_estop(false))
  std::uint64_t bounces = 0;        // pending releases cancelled by a press edge within `debounce`
  std::uint64_t foreign_edges = 0;  // edges of another line
};

class EstopInput {
 public:
  // Throws std::invalid_argument for a negative debounce. Calls limiter.set_estop(start_active).
  EstopInput(const EstopInputOptions& options, MotorCommandLimiter& limiter, Time start);

  void on_edge(const GpioEdge& edge);             // uses edge.event_time (kernel time)
  void on_level(bool physical_high, Time time);   // a sampled level (start-up, or after overflow)
  void update(Time now);                          // completes a debounced release

  bool active() const { return active_; }
  bool release_pending() const { return release_pending_; }
  const EstopInputCounts& counts() const { return counts_; }

 private:
  void observe(bool pressed, Time time);

  EstopInputOptions options_;
  MotorCommandLimiter& limiter_;
  bool active_;
  bool release_pending_ = false;
  Time released_since_;
  EstopInputCounts counts_;
};

}  // namespace cairn::drivers
