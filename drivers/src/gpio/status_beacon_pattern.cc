#include "cairn/drivers/gpio/status_beacon_pattern.h"

namespace cairn::drivers {
namespace {

constexpr Duration ms(std::int64_t v) { return Duration::milliseconds(v); }

}  // namespace

const char* to_string(AutonomyMode mode) {
  switch (mode) {
    case AutonomyMode::kTeleop: return "teleop";
    case AutonomyMode::kAutonomous: return "autonomous";
    case AutonomyMode::kEstop: return "estop";
    case AutonomyMode::kFault: return "fault";
  }
  return "fault";
}

BeaconPattern beacon_pattern(AutonomyMode mode) {
  switch (mode) {
    case AutonomyMode::kTeleop: return {ms(1000), {{{ms(0), ms(1000)}, {}}}, 1};
    case AutonomyMode::kAutonomous: return {ms(1000), {{{ms(0), ms(500)}, {}}}, 1};
    case AutonomyMode::kEstop: return {ms(200), {{{ms(0), ms(100)}, {}}}, 1};
    case AutonomyMode::kFault: return {ms(1000), {{{ms(0), ms(100)}, {ms(200), ms(300)}}}, 2};
  }
  return {ms(1000), {{{ms(0), ms(100)}, {ms(200), ms(300)}}}, 2};
}

bool beacon_on(AutonomyMode mode, Duration since_mode_start) {
  const BeaconPattern p = beacon_pattern(mode);
  const std::int64_t t = since_mode_start.ns() > 0 ? since_mode_start.ns() % p.period.ns() : 0;
  for (std::size_t i = 0; i < p.on_count; ++i) {
    if (t >= p.on[i].begin.ns() && t < p.on[i].end.ns()) return true;
  }
  return false;
}

StatusBeacon::StatusBeacon(BinaryOutput& output, AutonomyMode mode, Time now)
    : output_(output), mode_(mode), mode_start_(now) {}

void StatusBeacon::set_mode(AutonomyMode mode, Time now) {
  if (mode == mode_) return;
  mode_ = mode;
  mode_start_ = now;
}

Result<void> StatusBeacon::update(Time now) {
  const bool level = beacon_on(mode_, now - mode_start_);
  if (written_ && level == level_) return {};
  Result<void> r = output_.set(level);
  if (!r.ok()) {
    ++write_failures_;
    written_ = false;  // retry on the next update
    return r;
  }
  written_ = true;
  level_ = level;
  return {};
}

}  // namespace cairn::drivers
