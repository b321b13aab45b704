#pragma once
// Continental ARS548 RDI radar: UDP (SOME/IP event) payloads, big-endian. Layout as implemented by
// TIER IV nebula (continental_ars548.hpp, read for this work; Continental's own interface
// specification was not available): 8-byte header (u16 service id = 0, u16 method id, u32 length
// of the rest), then per method:
//   336 detection list  35336 B  (header length 35328)  ← decoded here
//   329 object list      9401 B  (9393)                 ← classified, not decoded
//   380 sensor status      84 B  (76)                   ← classified, not decoded
//   396 filter status     330 B  (322)                  ← classified, not decoded
// Detection list after the header: SOME/IP client/session ids and versions (8 B), E2E P07 header
// (u64 crc, u32 length, u32 sequence counter, u32 data id), timestamp (u32 ns, u32 s, u8 sync
// status), u32 event data qualifier, u8 extended qualifier, u16 origin invalid flags, origin
// x/y/z/roll/pitch/yaw each as value + std (f32), u8 list invalid flags, 800 detection slots of 44 B
// (continental_ars548_layout.h), f32 radial-velocity domain min/max, u32 number of detections,
// f32 alignment azimuth/elevation correction, u8 alignment status, 14 reserved bytes.
//
// Pure decoder: no I/O, no exceptions; malformed payloads return a status. The E2E CRC is not
// checked (its polynomial/coverage is not documented in the source read).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cairn/core/measurements.h"
#include "cairn/core/time.h"

namespace cairn::drivers {

enum class Ars548PacketKind : std::uint8_t { kDetectionList, kObjectList, kSensorStatus, kFilterStatus, kUnknown };

enum class Ars548Status : std::uint8_t {
  kOk = 0,
  kShortPacket,          // fewer than the 8 header bytes
  kBadServiceId,         // service id != 0
  kUnknownMethod,        // method id not one of the four above
  kBadLength,            // UDP size or header length field does not match the method
  kTooManyDetections,    // number_of_detections > 800
};
inline constexpr std::size_t kArs548StatusCount = 6;
const char* to_string(Ars548Status status);

struct Ars548Detection {
  float azimuth_angle_rad = 0, azimuth_angle_std_rad = 0;
  std::uint8_t invalid_flags = 0;  // bit 0 distance, 1 distance std, 2 azimuth, 3 azimuth std,
                                   // 4 elevation, 5 elevation std, 6 range rate, 7 range rate std
  float elevation_angle_rad = 0, elevation_angle_std_rad = 0;
  float range_m = 0, range_std_m = 0;
  float range_rate_m_s = 0, range_rate_std_m_s = 0;
  std::int8_t rcs_dbsm = 0;
  std::uint16_t measurement_id = 0;
  std::uint8_t positive_predictive_value = 0;  // %
  std::uint8_t classification = 0;
  std::uint8_t multi_target_probability = 0;   // %
  std::uint16_t object_id = 0;
  std::uint8_t ambiguity_flag = 0;
  std::uint16_t sort_index = 0;

  bool invalid_distance() const { return (invalid_flags & 0x01) != 0; }
  bool invalid_azimuth() const { return (invalid_flags & 0x04) != 0; }
  bool invalid_elevation() const { return (invalid_flags & 0x10) != 0; }
  bool invalid_range_rate() const { return (invalid_flags & 0x40) != 0; }
};

struct Ars548DetectionList {
  std::uint32_t timestamp_ns = 0;
  std::uint32_t timestamp_s = 0;
  std::uint8_t timestamp_sync_status = 0;  // 1 SYNC_OK, 2 NEVER_SYNC, 3 SYNC_LOST
  std::uint64_t e2e_crc = 0;
  std::uint32_t e2e_sequence_counter = 0;
  std::uint32_t event_data_qualifier = 0;
  std::uint8_t extended_qualifier = 0;
  std::uint16_t origin_invalid_flags = 0;
  float origin_x_m = 0, origin_x_std_m = 0, origin_y_m = 0, origin_y_std_m = 0, origin_z_m = 0, origin_z_std_m = 0;
  float origin_roll_rad = 0, origin_roll_std_rad = 0, origin_pitch_rad = 0, origin_pitch_std_rad = 0;
  float origin_yaw_rad = 0, origin_yaw_std_rad = 0;
  std::uint8_t list_invalid_flags = 0;
  std::vector<Ars548Detection> detections;  // the first number_of_detections slots
  float radial_velocity_domain_min_m_s = 0, radial_velocity_domain_max_m_s = 0;
  float alignment_azimuth_correction_rad = 0, alignment_elevation_correction_rad = 0;
  std::uint8_t alignment_status = 0;

  Time device_time() const { return Time::from_ns(static_cast<std::int64_t>(timestamp_s) * 1'000'000'000 + timestamp_ns); }
};

// Checks the 8-byte header and the size for the method. kOk with `kind` set, or the reason.
Ars548Status classify_continental_ars548_packet(std::span<const std::byte> udp_payload, Ars548PacketKind& kind);

// Decodes a detection-list payload (method 336). Reuse `out` to keep the steady state allocation-free.
Ars548Status decode_continental_ars548_detection_list(std::span<const std::byte> udp_payload, Ars548DetectionList& out);

// Detections → RadarDetections in the sensor frame (x forward, y left, z up):
// x = r cos(el) cos(az), y = r cos(el) sin(az), z = r sin(el); doppler = range rate (positive =
// receding). The ARS548 reports no SNR: snr_db carries the RCS in dBsm, noise_db is NaN.
// Detections flagged with invalid distance/azimuth/elevation are skipped.
void continental_ars548_to_radar_detections(const Ars548DetectionList& list, Time receive_time, RadarDetections& out);

}  // namespace cairn::drivers
