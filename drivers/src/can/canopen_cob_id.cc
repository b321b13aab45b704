#include "cairn/drivers/can/canopen_cob_id.h"

namespace cairn::drivers {

CanopenCobId classify_canopen_cob_id(std::uint32_t id, bool extended) {
  if (extended || id > 0x7FF) return {};
  if (id == 0x000) return {CanopenFunction::kNmt, 0};
  if (id == 0x080) return {CanopenFunction::kSync, 0};
  if (id == 0x100) return {CanopenFunction::kTime, 0};
  const auto node = static_cast<std::uint8_t>(id & 0x7F);
  if (node == 0) return {};
  static constexpr CanopenFunction kByBase[16] = {
      CanopenFunction::kNotCanopen,  CanopenFunction::kEmcy,        CanopenFunction::kNotCanopen,
      CanopenFunction::kTpdo1,       CanopenFunction::kRpdo1,       CanopenFunction::kTpdo2,
      CanopenFunction::kRpdo2,       CanopenFunction::kTpdo3,       CanopenFunction::kRpdo3,
      CanopenFunction::kTpdo4,       CanopenFunction::kRpdo4,       CanopenFunction::kSdoResponse,
      CanopenFunction::kSdoRequest,  CanopenFunction::kNotCanopen,  CanopenFunction::kHeartbeat,
      CanopenFunction::kNotCanopen};
  const CanopenFunction function = kByBase[id >> 7];
  if (function == CanopenFunction::kNotCanopen) return {};
  return {function, node};
}

const char* to_string(CanopenFunction function) {
  switch (function) {
    case CanopenFunction::kNotCanopen: return "none";
    case CanopenFunction::kNmt: return "NMT";
    case CanopenFunction::kSync: return "SYNC";
    case CanopenFunction::kEmcy: return "EMCY";
    case CanopenFunction::kTime: return "TIME";
    case CanopenFunction::kTpdo1: return "TPDO1";
    case CanopenFunction::kRpdo1: return "RPDO1";
    case CanopenFunction::kTpdo2: return "TPDO2";
    case CanopenFunction::kRpdo2: return "RPDO2";
    case CanopenFunction::kTpdo3: return "TPDO3";
    case CanopenFunction::kRpdo3: return "RPDO3";
    case CanopenFunction::kTpdo4: return "TPDO4";
    case CanopenFunction::kRpdo4: return "RPDO4";
    case CanopenFunction::kSdoResponse: return "SDO_RESPONSE";
    case CanopenFunction::kSdoRequest: return "SDO_REQUEST";
    case CanopenFunction::kHeartbeat: return "HEARTBEAT";
  }
  return "none";
}

CanopenNmtState canopen_nmt_state_from_byte(std::uint8_t byte) {
  switch (byte & 0x7F) {
    case 0x00: return CanopenNmtState::kBootUp;
    case 0x04: return CanopenNmtState::kStopped;
    case 0x05: return CanopenNmtState::kOperational;
    case 0x7F: return CanopenNmtState::kPreOperational;
    default: return CanopenNmtState::kInvalid;
  }
}

const char* to_string(CanopenNmtState state) {
  switch (state) {
    case CanopenNmtState::kUnknown: return "unknown";
    case CanopenNmtState::kBootUp: return "boot-up";
    case CanopenNmtState::kStopped: return "stopped";
    case CanopenNmtState::kOperational: return "operational";
    case CanopenNmtState::kPreOperational: return "pre-operational";
    case CanopenNmtState::kInvalid: return "invalid";
  }
  return "invalid";
}

}  // namespace cairn::drivers
