#include <fmt/format.h>

#include "decode_command.h"

namespace cairn::cli {

// Replaced by the xsens driver work (drivers issue).
int decode_xsens(const DecodeArguments& a) {
  fmt::print(stderr, "cairn decode: the {} decoder is not in this build yet\n", a.sensor);
  return 2;
}

}  // namespace cairn::cli
