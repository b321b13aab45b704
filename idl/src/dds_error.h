#pragma once
// Turns a negative dds_return_t into an exception for constructors (start-up code only).

#include <stdexcept>
#include <string>

#include <dds/dds.h>

namespace cairn::idl::dds {

inline dds_entity_t check_entity(dds_entity_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error("DDS: " + what + " failed: " + dds_strretcode(e));
  return e;
}

}  // namespace cairn::idl::dds
