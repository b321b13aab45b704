#pragma once
// A DataWriter. write() serialises the generated C struct at once (its sequences and strings may point
// at the caller's buffers: see sequence_view.h) and returns; with a RELIABLE QoS and a full history it
// waits at most QosSettings::max_blocking, so only the thread that writes ever waits on a subscriber.

#include <cstdint>

#include <dds/dds.h>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/idl/dds/qos.h"
#include "cairn/idl/dds/topic.h"

namespace cairn::idl::dds {

class Writer {
 public:
  Writer(const Topic& topic, const QosSettings& qos);  // throws std::runtime_error
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // `sample` is the generated C struct of the topic's type. Fails (never throws) on timeout or error.
  Result<void> write_raw(const void* sample);
  // Same, with an explicit source timestamp (ROS tools show it as the message's publish time).
  Result<void> write_raw(const void* sample, Time source_timestamp_realtime);
  template <typename T>
  Result<void> write(const T& sample) {
    return write_raw(&sample);
  }

  std::uint32_t matched_readers() const;
  dds_entity_t handle() const { return writer_; }

 private:
  dds_entity_t writer_ = 0;
};

}  // namespace cairn::idl::dds
