// libFuzzer target: the MJPEG/JPEG frame inspector on arbitrary bytes. Checks its own contract: a
// defect's offset never points past the input, and an accepted image has its EOI inside the input.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "cairn/drivers/camera/jpeg_frame_inspector.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  const cairn::drivers::JpegInspection r = cairn::drivers::inspect_jpeg_frame(bytes);
  if (r.offset > size) std::abort();
  if (r.ok() && (r.info.eoi_offset + 2 + r.info.trailing_bytes != size || r.info.width == 0 || r.info.scans == 0)) {
    std::abort();
  }
  return 0;
}
