#include "cairn/core/measurements.h"

namespace cairn {

const char* to_string(StreamKind kind) {
  switch (kind) {
    case StreamKind::kUdp: return "udp";
    case StreamKind::kSerial: return "serial";
    case StreamKind::kCan: return "can";
    case StreamKind::kCamera: return "camera";
    case StreamKind::kGpio: return "gpio";
  }
  return "unknown";
}

}  // namespace cairn
