#pragma once
// TI mmWave out-of-box demo (SDK 3.x) output frame on the data UART, protocols.md §5.2: a 40-byte
// little-endian header starting with the magic word 02 01 04 03 06 05 08 07, then `numTLVs` TLVs
// (u32 type, u32 payload length excluding the 8-byte TL header), then padding up to
// `totalPacketLen` (a multiple of 32 bytes on the device; not required here).
//
// decode_ti_mmwave_frame() is a pure function of one complete frame's bytes: no I/O, no logging, no
// exceptions; malformed input returns a TiMmwaveFrameStatus naming the reason. Reusing one
// TiMmwaveFrame across calls keeps the steady state allocation-free (vectors keep their capacity).
//
// Decoded TLVs: 1 detected points (x, y, z, velocity f32), 2 range profile, 3 noise profile (u16
// log-magnitude, Q9), 6 stats, 7 side info (snr, noise i16 in 0.1 dB), 9 temperature stats.
// Heat maps (4, 5, 8) are skipped by length and their payload sizes reported; unknown types are
// skipped and counted. Points are in the sensor frame of §5.2 (y boresight, x right, z up); positive
// velocity = moving away.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "cairn/core/measurements.h"
#include "cairn/core/time.h"

namespace cairn::drivers {

inline constexpr std::array<std::byte, 8> kTiMmwaveMagicWord = {std::byte{0x02}, std::byte{0x01}, std::byte{0x04},
                                                                std::byte{0x03}, std::byte{0x06}, std::byte{0x05},
                                                                std::byte{0x08}, std::byte{0x07}};
inline constexpr std::size_t kTiMmwaveHeaderBytes = 40;
inline constexpr std::size_t kTiMmwaveTlvHeaderBytes = 8;
inline constexpr std::size_t kTiMmwavePaddingMultiple = 32;  // MMWDEMO_OUTPUT_MSG_SEGMENT_LEN
inline constexpr std::size_t kTiMmwaveBytesPerPoint = 16;     // TLV 1: x, y, z, velocity f32
inline constexpr std::size_t kTiMmwaveBytesPerSideInfo = 4;   // TLV 7: snr, noise i16

enum class TiMmwaveTlvType : std::uint32_t {
  kDetectedPoints = 1,
  kRangeProfile = 2,
  kNoiseProfile = 3,
  kAzimuthStaticHeatMap = 4,
  kRangeDopplerHeatMap = 5,
  kStats = 6,
  kDetectedPointsSideInfo = 7,
  kAzimuthElevationStaticHeatMap = 8,
  kTemperatureStats = 9,
};

struct TiMmwaveFrameHeader {
  std::uint32_t version = 0;  // major·2^24 + minor·2^16 + bugfix·2^8 + build
  std::uint32_t total_packet_length_bytes = 0;
  std::uint32_t platform = 0;
  std::uint32_t frame_number = 0;
  std::uint32_t time_cpu_cycles = 0;
  std::uint32_t num_detected_objects = 0;
  std::uint32_t num_tlvs = 0;
  std::uint32_t subframe_number = 0;
};

// TLV 6, all fields as sent.
struct TiMmwaveStats {
  std::uint32_t inter_frame_processing_time_us = 0;
  std::uint32_t transmit_output_time_us = 0;
  std::uint32_t inter_frame_processing_margin_us = 0;
  std::uint32_t inter_chirp_processing_margin_us = 0;
  std::uint32_t active_frame_cpu_load_percent = 0;
  std::uint32_t inter_frame_cpu_load_percent = 0;
};

// TLV 9.
struct TiMmwaveTemperatureStats {
  std::int32_t temp_report_valid = 0;  // mmWaveLink return value (0 = valid, unverified)
  std::uint32_t time_ms = 0;
  std::array<std::int16_t, 10> temperatures_c{};  // Rx0..Rx3, Tx0..Tx2, PM, Dig0, Dig1
};

struct TiMmwaveFrame {
  TiMmwaveFrameHeader header;
  // receive_time as given to the decoder, frame_number from the header. snr_db/noise_db are NaN when
  // the frame has no side-info TLV.
  RadarDetections detections;
  bool has_side_info = false;
  std::vector<std::uint16_t> range_profile;  // TLV 2, raw Q9 log magnitude (value / 512)
  std::vector<std::uint16_t> noise_profile;  // TLV 3, same format
  std::optional<TiMmwaveStats> stats;
  std::optional<TiMmwaveTemperatureStats> temperature;
  std::uint32_t azimuth_static_heat_map_bytes = 0;      // TLV 4 payload size (skipped)
  std::uint32_t range_doppler_heat_map_bytes = 0;       // TLV 5 payload size (skipped)
  std::uint32_t azimuth_elevation_heat_map_bytes = 0;   // TLV 8 payload size (skipped)
  std::uint32_t unknown_tlvs = 0;                       // TLVs of other types, skipped by length

  void clear();
};

// Why a frame was rejected; the stream parser counts each.
enum class TiMmwaveFrameStatus : std::uint8_t {
  kOk = 0,
  kBadMagic,              // bytes do not start with the magic word
  kShortHeader,           // fewer than 40 bytes
  kBadTotalLength,        // totalPacketLen < 40, > max_frame_bytes, or more than the bytes given
  kTooManyTlvs,           // numTLVs > max_tlvs
  kTooManyDetections,     // numDetectedObj > max_detections
  kTlvOverrun,            // a TLV header or payload runs past totalPacketLen
  kBadTlvLength,          // a known TLV's payload length does not fit its type / numDetectedObj
  kDuplicateTlv,          // the same known TLV type twice in one frame
  kNonFinitePoint,        // NaN/inf coordinate or velocity in TLV 1
  kSideInfoWithoutPoints, // TLV 7 without TLV 1
};
inline constexpr std::size_t kTiMmwaveFrameStatusCount = 11;
const char* to_string(TiMmwaveFrameStatus status);

struct TiMmwaveDecoderOptions {
  std::size_t max_frame_bytes = 256 * 1024;  // larger totalPacketLen is treated as corrupt
  std::uint32_t max_tlvs = 32;               // the SDK sends at most 9 kinds
  std::uint32_t max_detections = 1024;       // SDK limit is far lower; guards allocation
  bool keep_profiles = true;                 // copy TLV 2/3 into the frame (else only skip them)
};

// Reads the 40-byte header (requires bytes.size() >= 40 and the magic word; does not validate the
// fields). Returns kOk, kShortHeader or kBadMagic.
TiMmwaveFrameStatus decode_ti_mmwave_header(std::span<const std::byte> bytes, TiMmwaveFrameHeader& header);

// Decodes one frame: `bytes` starts at the magic word and holds at least totalPacketLen bytes (extra
// bytes after the frame are ignored). On any status but kOk, `out` holds partial data and must not
// be used.
TiMmwaveFrameStatus decode_ti_mmwave_frame(std::span<const std::byte> bytes, Time receive_time, TiMmwaveFrame& out,
                                           const TiMmwaveDecoderOptions& options = {});

}  // namespace cairn::drivers
