#include "cairn/drivers/gpio/estop_input.h"

#include <stdexcept>

namespace cairn::drivers {

EstopInput::EstopInput(const EstopInputOptions& options, MotorCommandLimiter& limiter, Time start)
    : options_(options), limiter_(limiter), active_(options.start_active), released_since_(start) {
  if (options_.debounce < Duration()) throw std::invalid_argument("e-stop debounce must not be negative");
  limiter_.set_estop(active_);
}

void EstopInput::on_edge(const GpioEdge& edge) {
  if (edge.line != options_.line) {
    ++counts_.foreign_edges;
    return;
  }
  const bool physical_high = edge.direction == GpioEdge::Direction::kRising;
  observe(physical_high != options_.active_low, edge.event_time);
}

void EstopInput::on_level(bool physical_high, Time time) { observe(physical_high != options_.active_low, time); }

void EstopInput::observe(bool pressed, Time time) {
  if (pressed) {
    if (release_pending_) ++counts_.bounces;
    release_pending_ = false;
    if (!active_) {
      active_ = true;
      ++counts_.presses;
    }
    limiter_.set_estop(true);  // also re-latches the limiter's pulse for a repeated press edge
    return;
  }
  if (active_ && !release_pending_) {
    release_pending_ = true;
    released_since_ = time;
  }
  update(time);
}

void EstopInput::update(Time now) {
  if (!release_pending_ || now - released_since_ < options_.debounce) return;
  release_pending_ = false;
  active_ = false;
  ++counts_.releases;
  limiter_.set_estop(false);
}

}  // namespace cairn::drivers
