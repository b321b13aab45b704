#pragma once
// CiA 301 predefined connection set: which function an 11-bit COB-ID carries and for which node
// (protocols.md §4.7). Extended (29-bit) ids are not CANopen and classify as kNotCanopen.

#include <cstdint>

namespace cairn::drivers {

enum class CanopenFunction : std::uint8_t {
  kNotCanopen,  // extended id, RTR-free reserved ranges, or an id outside the predefined set
  kNmt,         // 0x000
  kSync,        // 0x080
  kEmcy,        // 0x080 + N
  kTime,        // 0x100
  kTpdo1, kRpdo1, kTpdo2, kRpdo2, kTpdo3, kRpdo3, kTpdo4, kRpdo4,  // 0x180 ... 0x500 + N
  kSdoResponse,  // 0x580 + N (server → client)
  kSdoRequest,   // 0x600 + N (client → server)
  kHeartbeat,    // 0x700 + N (also boot-up)
};

struct CanopenCobId {
  CanopenFunction function = CanopenFunction::kNotCanopen;
  std::uint8_t node_id = 0;  // 1..127 for per-node functions, 0 for NMT/SYNC/TIME
};

CanopenCobId classify_canopen_cob_id(std::uint32_t id, bool extended);
// "NMT", "SYNC", "EMCY", "TIME", "TPDO1", ..., "RPDO4", "SDO_RESPONSE", "SDO_REQUEST", "HEARTBEAT", "none".
const char* to_string(CanopenFunction function);

// NMT state carried by a heartbeat (payload byte 0, bit 7 masked off; protocols.md §4.7).
enum class CanopenNmtState : std::uint8_t {
  kUnknown,         // no heartbeat received yet
  kBootUp,          // 0x00
  kStopped,         // 0x04
  kOperational,     // 0x05
  kPreOperational,  // 0x7F
  kInvalid,         // any other value
};

CanopenNmtState canopen_nmt_state_from_byte(std::uint8_t byte);
const char* to_string(CanopenNmtState state);

// COB-IDs to send to a node.
inline constexpr std::uint32_t canopen_tpdo_cob_id(unsigned pdo_number, std::uint8_t node) {
  return 0x080U + 0x100U * pdo_number + node;  // TPDO1 = 0x180 + N ... TPDO4 = 0x480 + N
}
inline constexpr std::uint32_t canopen_rpdo_cob_id(unsigned pdo_number, std::uint8_t node) {
  return 0x100U + 0x100U * pdo_number + node;  // RPDO1 = 0x200 + N ... RPDO4 = 0x500 + N
}
inline constexpr std::uint32_t kCanopenSyncCobId = 0x080;
inline constexpr std::uint32_t canopen_heartbeat_cob_id(std::uint8_t node) { return 0x700U + node; }

}  // namespace cairn::drivers
