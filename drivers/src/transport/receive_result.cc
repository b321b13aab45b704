#include "cairn/drivers/transport/receive_result.h"

namespace cairn::drivers {

const char* to_string(ReceiveStatus status) {
  switch (status) {
    case ReceiveStatus::kOk: return "ok";
    case ReceiveStatus::kTimeout: return "timeout";
    case ReceiveStatus::kTruncated: return "truncated";
    case ReceiveStatus::kDisconnected: return "disconnected";
    case ReceiveStatus::kError: return "error";
  }
  return "unknown";
}

}  // namespace cairn::drivers
