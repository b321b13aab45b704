#pragma once
// Which CAN frames carry the left/right track encoder values and how to read them: either the CANopen
// TPDO preset (CiA 402 objects 0x6064 position actual value and 0x606C velocity actual value mapped
// into one TPDO per motor controller, SYNC-timestamped, heartbeat-supervised; protocols.md §4.7) or a
// custom per-signal description. Read from YAML by read_track_encoder_config() with the strict
// ConfigMap reader (throws ConfigError with file:line:column).
//
// YAML (the map handed to read_track_encoder_config):
//
//   preset: canopen_tpdo            # or: custom
//   canopen_tpdo:                   # with preset canopen_tpdo
//     left_node_id: 1               # 1..127
//     right_node_id: 2
//     tpdo: 1                       # 1..4 → COB-ID 0x180/0x280/0x380/0x480 + node id
//     position_offset_bytes: 0      # INTEGER32 LE 0x6064 (mapping 0x60640020), optional, -1 = not mapped
//     velocity_offset_bytes: 4      # INTEGER32 LE 0x606C (mapping 0x606C0020)
//     velocity_unit: counts_per_s   # or rpm (motor shaft revolutions per minute)
//     counts_per_motor_rev: 4096    # encoder increments per motor revolution (counts_per_s only)
//     gear_ratio: 30                # motor revolutions per sprocket revolution
//     sprocket_radius_m: 0.1        # effective drive-sprocket radius (track pitch line)
//     left_inverted: false          # controller reports forward as negative
//     right_inverted: true
//     heartbeat_timeout_s: 0.2      # 1.5-2 x the producer heartbeat time (0x1017)
//     sync_timestamps: true         # stamp PDOs with the preceding SYNC (values sampled at SYNC)
//   left:                           # with preset custom, and the same for right:
//     velocity: {id: 0x181, extended: false, offset_bytes: 4, length_bytes: 4, byte_order: little,
//                signed: true, scale: 0.001}           # scale = m/s per raw count
//     position: {id: 0x181, offset_bytes: 0, length_bytes: 2, byte_order: little, signed: false,
//                counter_wrap: true}                    # optional; ticks, unwrapped when counter_wrap
//
// ids are hex (0x...) or decimal.

#include <cstdint>
#include <optional>

#include "cairn/core/config_reader.h"
#include "cairn/core/time.h"
#include "cairn/drivers/can/can_signal.h"

namespace cairn::drivers {

struct TrackEncoderSide {
  CanSignalSpec velocity;                 // scale: m/s per raw count
  std::optional<CanSignalSpec> position;  // ticks (scale unused); counter_wrap → unwrapped to int64
};

struct CanopenSupervision {
  std::uint8_t left_node_id = 1;
  std::uint8_t right_node_id = 2;
  Duration heartbeat_timeout = Duration::milliseconds(200);
  bool sync_timestamps = true;
};

struct TrackEncoderConfig {
  TrackEncoderSide left;
  TrackEncoderSide right;
  std::optional<CanopenSupervision> canopen;  // set by the CANopen preset: SYNC and heartbeats
};

enum class CanopenVelocityUnit : std::uint8_t { kCountsPerSecond, kMotorRpm };

struct CanopenTpdoPreset {
  std::uint8_t left_node_id = 1;
  std::uint8_t right_node_id = 2;
  unsigned tpdo_number = 1;                 // 1..4
  int position_offset_bytes = 0;            // -1: position not mapped
  int velocity_offset_bytes = 4;
  CanopenVelocityUnit velocity_unit = CanopenVelocityUnit::kCountsPerSecond;
  double counts_per_motor_rev = 4096.0;
  double gear_ratio = 1.0;
  double sprocket_radius_m = 0.1;
  bool left_inverted = false;
  bool right_inverted = false;
  Duration heartbeat_timeout = Duration::milliseconds(200);
  bool sync_timestamps = true;
};

// Track speed per velocity count: 2π·r / (counts_per_rev × gear) for counts/s, 2π·r / (60 × gear) for
// motor rpm (protocols.md §4.7).
double canopen_velocity_m_s_per_count(const CanopenTpdoPreset& preset);

// Throws std::invalid_argument for node ids outside 1..127, equal node ids, tpdo outside 1..4,
// offsets that do not fit 8 bytes or overlap, non-positive mechanics or timeout.
TrackEncoderConfig make_canopen_tpdo_config(const CanopenTpdoPreset& preset);

// Reads the YAML above from `map` (declaring its keys; the caller calls finish() on the top map).
TrackEncoderConfig read_track_encoder_config(ConfigMap& map);
// Loads a file holding only this map and finishes it.
TrackEncoderConfig load_track_encoder_config(const std::filesystem::path& path);

}  // namespace cairn::drivers
