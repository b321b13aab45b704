#pragma once
// Writes TI mmWave out-of-box demo output frames (protocols.md §5.2), the inverse of
// decode_ti_mmwave_frame(): for tests, the CLI integration test and the simulator. TLV order as the
// SDK demo sends them: 1 points, 2 range profile, 3 noise profile, extra TLVs, 6 stats, 7 side info,
// 9 temperature. SNR and noise are rounded to the 0.1 dB wire resolution.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "cairn/core/measurements.h"
#include "cairn/drivers/radar/ti_mmwave_frame.h"

namespace cairn::drivers {

struct TiMmwaveRawTlv {
  std::uint32_t type = 0;
  std::vector<std::byte> payload;
};

struct TiMmwaveFrameContent {
  std::uint32_t version = 0x03060000;  // SDK 3.6.0.0
  std::uint32_t platform = 0xA1843;
  std::uint32_t frame_number = 0;
  std::uint32_t time_cpu_cycles = 0;
  std::uint32_t subframe_number = 0;
  std::vector<RadarDetection> detections;
  bool points = true;      // write TLV 1 (when there are detections)
  bool side_info = true;   // write TLV 7 (when there are detections)
  std::vector<std::uint16_t> range_profile;  // TLV 2 when not empty
  std::vector<std::uint16_t> noise_profile;  // TLV 3 when not empty
  std::vector<TiMmwaveRawTlv> extra_tlvs;    // e.g. heat maps, written after TLV 3
  std::optional<TiMmwaveStats> stats;
  std::optional<TiMmwaveTemperatureStats> temperature;
  bool pad_to_32_bytes = true;  // pad totalPacketLen to a multiple of 32 like the device
};

// Appends one encoded frame to `out`.
void encode_ti_mmwave_frame(const TiMmwaveFrameContent& content, std::vector<std::byte>& out);

}  // namespace cairn::drivers
