#include <fmt/format.h>

#include "decode_command.h"

namespace cairn::cli {

// Replaced by the ti_mmwave driver work (drivers issue).
int decode_ti_mmwave(const DecodeArguments& a) {
  fmt::print(stderr, "cairn decode: the {} decoder is not in this build yet\n", a.sensor);
  return 2;
}

}  // namespace cairn::cli
