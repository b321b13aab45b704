#pragma once
// One simulated device: produces its raw byte messages (UDP payloads, serial chunks, CAN wire frames)
// in receive-time order. The Simulation merges all devices by next_time().

#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "cairn/core/time.h"

namespace cairn::sim {

// receive_time: simulated host receive time; stream_id: RawStreamTable id of the target stream.
using EmitFn = std::function<void(Time receive_time, std::uint16_t stream_id, std::span<const std::byte> bytes)>;

class DeviceSimulator {
 public:
  virtual ~DeviceSimulator() = default;
  virtual const std::string& name() const = 0;
  // Receive time of the next message, Time::max() when done.
  virtual Time next_time() const = 0;
  // Emits exactly one message (the one at next_time()) and advances.
  virtual void emit_next(const EmitFn& emit) = 0;
};

}  // namespace cairn::sim
