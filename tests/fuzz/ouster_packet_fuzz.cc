// libFuzzer target: Ouster lidar packet parsing, frame assembly and digesting for every profile, and
// both IMU packet decoders, must never crash or read out of bounds on arbitrary bytes. Byte 0 picks
// the profile, byte 1 the rows; the rest is padded or cut to that profile's packet size (so the
// column and pixel paths are reached), and also fed unmodified (so the size checks are exercised).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cairn/drivers/ouster/ouster_digest.h"
#include "cairn/drivers/ouster/ouster_imu_packet.h"
#include "cairn/drivers/ouster/ouster_scan_batcher.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cairn::drivers;
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  (void)decode_ouster_legacy_imu_packet(bytes);
  (void)decode_ouster_nmea_imu_packet(bytes);
  if (size < 2) return 0;
  static constexpr std::array<OusterLidarProfile, 6> kProfiles = {
      OusterLidarProfile::kLegacy, OusterLidarProfile::kRng19Rfl8Sig16Nir16, OusterLidarProfile::kRng19Rfl8Sig16Nir16Dual,
      OusterLidarProfile::kRng15Rfl8Nir8, OusterLidarProfile::kFiveWordPixel, OusterLidarProfile::kFusaRng15Rfl8Nir8Dual};
  static constexpr std::array<int, 4> kRows = {16, 32, 64, 128};
  const OusterLidarProfile profile = kProfiles[data[0] % kProfiles.size()];
  const int rows = kRows[data[1] % kRows.size()];
  auto format = OusterPacketFormat::create(profile, rows, 16);
  if (!format) return 0;
  const auto body = bytes.subspan(2);
  std::vector<std::byte> packet(body.begin(), body.end());
  packet.resize(format->packet_size());

  OusterScanBatcher batcher(*format, 256);  // small W keeps runs fast; larger ids take the skip path
  OusterPacketDigester digester(*format);
  for (const auto& p : {std::span<const std::byte>(packet), body}) {
    (void)digester.add(p);
    auto r = batcher.add_packet(p);
    if (r && r->has_value() && (*r)->valid_columns > 256) __builtin_trap();
  }
  // A second packet of the next frame finishes the first.
  if (!packet.empty()) packet[format->legacy() ? 10 : 2] ^= std::byte{1};
  (void)batcher.add_packet(packet);
  if (auto s = batcher.flush()) (void)ouster_scan_digest(*s);
  (void)digester.finish();
  return 0;
}
