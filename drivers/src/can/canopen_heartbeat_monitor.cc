#include "cairn/drivers/can/canopen_heartbeat_monitor.h"

#include <stdexcept>
#include <string>

namespace cairn::drivers {

const char* to_string(NodeHealth health) {
  switch (health) {
    case NodeHealth::kNeverSeen: return "never-seen";
    case NodeHealth::kAlive: return "alive";
    case NodeHealth::kTimedOut: return "timed-out";
  }
  return "timed-out";
}

CanopenHeartbeatMonitor::CanopenHeartbeatMonitor(std::vector<std::uint8_t> node_ids, Duration timeout, Time start)
    : timeout_(timeout), start_(start) {
  if (timeout <= Duration()) throw std::invalid_argument("heartbeat timeout must be positive");
  for (const std::uint8_t id : node_ids) {
    if (id < 1 || id > 127) throw std::invalid_argument("CANopen node id " + std::to_string(id) + " outside 1..127");
    NodeStatus status;
    status.node_id = id;
    status.last_heartbeat = start;
    nodes_.push_back(status);
  }
}

bool CanopenHeartbeatMonitor::on_frame(const CanFrame& frame, Time time) {
  if (frame.extended || frame.rtr || frame.error || frame.fd || frame.len != 1) return false;
  const CanopenCobId cob = classify_canopen_cob_id(frame.id, frame.extended);
  if (cob.function != CanopenFunction::kHeartbeat) return false;
  for (NodeStatus& node : nodes_) {
    if (node.node_id != cob.node_id) continue;
    node.state = canopen_nmt_state_from_byte(frame.data[0]);
    node.health = NodeHealth::kAlive;
    node.last_heartbeat = time;
    ++node.heartbeats;
    return true;
  }
  return false;
}

void CanopenHeartbeatMonitor::update(Time now) {
  for (NodeStatus& node : nodes_) {
    const Time since = node.heartbeats == 0 ? start_ : node.last_heartbeat;
    if (now - since > timeout_) {
      if (node.health != NodeHealth::kTimedOut) ++node.timeouts;
      node.health = NodeHealth::kTimedOut;
    }
  }
}

const NodeStatus* CanopenHeartbeatMonitor::node(std::uint8_t node_id) const {
  for (const NodeStatus& node : nodes_) {
    if (node.node_id == node_id) return &node;
  }
  return nullptr;
}

bool CanopenHeartbeatMonitor::all_operational() const {
  for (const NodeStatus& node : nodes_) {
    if (node.health != NodeHealth::kAlive || node.state != CanopenNmtState::kOperational) return false;
  }
  return true;
}

}  // namespace cairn::drivers
