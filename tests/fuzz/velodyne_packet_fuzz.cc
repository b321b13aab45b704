// libFuzzer target: VelodynePacketDecoder (every model, every return selection) and the position
// packet decoder must never crash or read out of bounds on arbitrary bytes.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "cairn/drivers/velodyne/velodyne_position_packet.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cairn::drivers;
  static const VelodynePacketDecoder decoders[] = {
      VelodynePacketDecoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16)),
      VelodynePacketDecoder(VelodyneCalibration::builtin(VelodyneModel::kPuckHiRes)),
      VelodynePacketDecoder(VelodyneCalibration::builtin(VelodyneModel::kVlp32c)),
      VelodynePacketDecoder(VelodyneCalibration::builtin(VelodyneModel::kHdl32e)),
  };
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  std::vector<VelodynePoint> points;
  for (const VelodynePacketDecoder& d : decoders) {
    for (auto which : {VelodyneReturnSelection::kAll, VelodyneReturnSelection::kStrongest, VelodyneReturnSelection::kLast}) {
      points.clear();
      auto r = d.decode(bytes, which, points);
      if (r.ok() && points.size() > VelodynePacketDecoder::kMaxPointsPerPacket) __builtin_trap();
    }
  }
  (void)decode_velodyne_position_packet(bytes);
  return 0;
}
