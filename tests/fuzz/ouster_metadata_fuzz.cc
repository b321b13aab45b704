// libFuzzer target: the Ouster metadata JSON parser must reject malformed input with an Error, never
// crash; accepted metadata must give consistent sizes and a usable packet format / XYZ table.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/drivers/ouster/ouster_packet_format.h"
#include "cairn/drivers/ouster/ouster_xyz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cairn::drivers;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto md = parse_ouster_metadata(text);
  if (!md) return 0;
  const auto h = static_cast<std::size_t>(md->pixels_per_column);
  if (md->beam_altitude_angles_deg.size() != h || md->beam_azimuth_angles_deg.size() != h ||
      md->pixel_shift_by_row.size() != h || md->columns_per_frame < 1 ||
      md->columns_per_frame % md->columns_per_packet != 0) {
    __builtin_trap();
  }
  (void)OusterPacketFormat::from_metadata(*md);
  if (static_cast<std::size_t>(md->columns_per_frame) * h <= (1U << 16)) {
    const OusterXyzLut lut(*md);
    (void)lut.point(0, 0, 1000);
  }
  return 0;
}
