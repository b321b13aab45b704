#pragma once
// Heartbeat supervision (CiA 301 heartbeat consumer) of the nodes a driver depends on: each node's last
// NMT state and whether its heartbeat (COB-ID 0x700 + N, protocols.md §4.7) is overdue. Recommended
// timeout: 1.5–2 × the producer heartbeat time (0x1017). Time is injected; no clocks inside.
// Not thread-safe.

#include <cstdint>
#include <vector>

#include "cairn/core/time.h"
#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/can/canopen_cob_id.h"

namespace cairn::drivers {

enum class NodeHealth : std::uint8_t {
  kNeverSeen,    // no heartbeat since supervision started, and the timeout has not elapsed yet
  kAlive,        // heartbeat within the timeout
  kTimedOut,     // last heartbeat (or supervision start, if none) older than the timeout
};

const char* to_string(NodeHealth health);

struct NodeStatus {
  std::uint8_t node_id = 0;
  CanopenNmtState state = CanopenNmtState::kUnknown;  // from the latest heartbeat (kept after a timeout)
  NodeHealth health = NodeHealth::kNeverSeen;
  Time last_heartbeat;
  std::uint64_t heartbeats = 0;
  std::uint64_t timeouts = 0;  // transitions into kTimedOut
};

class CanopenHeartbeatMonitor {
 public:
  // Supervision of `node_ids` (1..127) starts at `start` with the given timeout (> 0).
  CanopenHeartbeatMonitor(std::vector<std::uint8_t> node_ids, Duration timeout, Time start);

  // Feeds one frame; returns true when it was a heartbeat of a supervised node (1 data byte).
  bool on_frame(const CanFrame& frame, Time time);
  // Re-evaluates the timeouts at `now` (call once per cycle); counts transitions into kTimedOut.
  void update(Time now);

  const std::vector<NodeStatus>& nodes() const { return nodes_; }
  const NodeStatus* node(std::uint8_t node_id) const;
  // True when every supervised node is kAlive and operational (as of the last update()/on_frame()).
  bool all_operational() const;

 private:
  std::vector<NodeStatus> nodes_;
  Duration timeout_;
  Time start_;
};

}  // namespace cairn::drivers
