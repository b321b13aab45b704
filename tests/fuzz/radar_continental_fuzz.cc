// libFuzzer target: the Continental ARS548 packet classifier and detection-list decoder, and the SRR520
// detection assembler fed with CAN frames cut from the input, must never crash or read out of bounds. Short inputs are also tried as the header of a full-size detection list
// (the decoder only accepts exact sizes, so random input alone would rarely reach the body).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cairn/drivers/radar/continental_ars548.h"
#include "cairn/drivers/radar/continental_ars548_layout.h"
#include "cairn/drivers/radar/continental_srr520.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cairn::drivers;
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  Ars548PacketKind kind;
  (void)classify_continental_ars548_packet(bytes, kind);
  Ars548DetectionList list;
  (void)decode_continental_ars548_detection_list(bytes, list);

  static std::vector<std::byte> full(ars548_layout::kDetectionListBytes);
  std::fill(full.begin(), full.end(), std::byte{0});
  full[2] = std::byte{0x01};
  full[3] = std::byte{0x50};
  full[6] = std::byte{0x8A};
  std::copy_n(bytes.begin(), std::min(size, full.size() - 8), full.begin() + 8);
  if (decode_continental_ars548_detection_list(full, list) == Ars548Status::kOk) {
    if (list.detections.size() > ars548_layout::kMaxDetections) __builtin_trap();
    cairn::RadarDetections dets;
    continental_ars548_to_radar_detections(list, cairn::Time(), dets);
  }
  // SRR520: [u8 id selector][u8 length][payload] records.
  static const std::uint32_t kIds[] = {kSrr520NearHeaderId, kSrr520NearElementId, kSrr520HrrHeaderId, kSrr520HrrElementId, 700};
  Srr520DetectionAssembler assembler;
  std::size_t off = 0;
  while (off + 2 <= size) {
    const std::uint32_t id = kIds[data[off] % 5];
    const std::size_t n = std::min<std::size_t>(data[off + 1] % 65, size - off - 2);
    if (const Srr520DetectionList* l = assembler.push(id, bytes.subspan(off + 2, n))) {
      if (l->detections.size() != l->number_of_detections || l->detections.size() > kSrr520MaxNearDetections) __builtin_trap();
    }
    off += 2 + n;
  }
  return 0;
}
