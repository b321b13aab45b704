#include "cairn/drivers/xsens/xsens_error_code.h"

#include <cstdio>

namespace cairn::drivers {

const char* xsens_error_text(std::uint8_t code) {
  switch (code) {
    case 3: return "Period sent is invalid";
    case 4: return "Message invalid or not implemented";
    case 30: return "Timer overflow during measurement";
    case 32: return "Baud rate does not comply with valid range";
    case 33: return "Invalid parameter";
    case 40: return "Device error - try updating the firmware";
    case 41: return "Data overflow: device produces more data than the bus can carry (baud too low)";
    case 42: return "Sample buffer full during a communication outage";
    case 43: return "External trigger not behaving as configured";
    case 44: return "Sample-order error in the stream";
    case 45: return "Power dip detected and recovered";
    case 46: return "Current limiter activated, device shut down";
    case 47: return "Device temperature outside operational limits";
    default: return nullptr;
  }
}

std::string describe_xsens_error(std::uint8_t code) {
  char head[32];
  std::snprintf(head, sizeof(head), "error %u (0x%02X): ", static_cast<unsigned>(code), static_cast<unsigned>(code));
  const char* text = xsens_error_text(code);
  return std::string(head) + (text != nullptr ? text : "unknown error code");
}

}  // namespace cairn::drivers
