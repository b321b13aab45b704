#pragma once
// Hand-over of actuator angle evidence to the lidar stage that assembles actuated sweeps: index pulses
// (GPIO edges, one per turn) and absolute encoder angles (e.g. from a CAN frame). The thread that
// decodes the evidence pushes; the lidar stage drains the feed into its ActuatorAngleModel before each
// packet. A single-producer single-consumer ring of plain values: no lock, no allocation after
// construction. In lockstep replay the producer's stage completes its queue element only after
// pushing here, so the lidar stage sees every earlier event: the assembly is deterministic.
//
// The GPIO index-pulse decoder (drivers/gpio) connects through push_index_pulse(); until it does, a
// gpio_index_pulse mount receives nothing and its points are dropped as "no angle" (counted).

#include <atomic>
#include <cstdint>
#include <vector>

#include "cairn/core/measurements.h"
#include "cairn/core/time.h"

namespace cairn::daemon {

struct ActuatorEvent {
  enum class Kind : std::uint8_t { kIndexPulse, kEncoderAngle };
  Kind kind = Kind::kIndexPulse;
  Time time;               // host CLOCK_MONOTONIC time of the pulse / the encoder reading
  double angle_rad = 0.0;  // encoder readings only (any 2π multiple)
};

class ActuatorAngleFeed {
 public:
  // `capacity` rounded up to a power of two (>= 2).
  explicit ActuatorAngleFeed(std::uint32_t capacity = 1024);

  // Producer. False (counted in overflows()) when the ring is full: the consumer is not keeping up.
  bool push_index_pulse(const GpioEdge& edge) { return push({ActuatorEvent::Kind::kIndexPulse, edge.event_time, 0.0}); }
  bool push_encoder_angle(Time time, double angle_rad) {
    return push({ActuatorEvent::Kind::kEncoderAngle, time, angle_rad});
  }
  bool push(const ActuatorEvent& event);

  // Consumer.
  bool pop(ActuatorEvent& event);

  std::uint64_t pushed() const { return tail_.load(std::memory_order_relaxed); }
  std::uint64_t overflows() const { return overflows_.load(std::memory_order_relaxed); }

 private:
  std::vector<ActuatorEvent> ring_;
  std::uint64_t mask_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // consumer
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // producer
  std::atomic<std::uint64_t> overflows_{0};
};

}  // namespace cairn::daemon
