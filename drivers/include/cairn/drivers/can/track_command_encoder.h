#pragma once
// Encodes left/right track speed commands into CAN frames ready for CanSocket::send (via
// encode_wire_frame): either the CANopen RPDO preset (CiA 402 0x60FF target velocity, INTEGER32 LE,
// mapped at the start of RPDO n of each motor controller: COB-ID 0x200/0x300/0x400/0x500 + node id)
// or YAML-described command signals (the same CanSignalSpec as the encoder decoding; raw = speed /
// scale, rounded and saturated to the field). When both signals share one id they go into one frame.
//
// YAML (map handed to read_track_command_encoding):
//   preset: canopen_rpdo             # or: custom
//   canopen_rpdo: {left_node_id: 1, right_node_id: 2, rpdo: 1, velocity_unit: counts_per_s,
//                  counts_per_motor_rev: 4096, gear_ratio: 30, sprocket_radius_m: 0.1,
//                  left_inverted: false, right_inverted: true}
//   left:  {id: 0x201, offset_bytes: 0, length_bytes: 2, byte_order: little, signed: true, scale: 0.001}
//   right: {id: 0x201, offset_bytes: 2, length_bytes: 2, byte_order: little, signed: true, scale: 0.001}
//
// encode and decode are pure and allocation-free. decode_track_command_frame is the drive
// controller's side (the simulator's track drives read cairnd's commands with it).

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>

#include "cairn/core/config_reader.h"
#include "cairn/core/result.h"
#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/can/can_signal.h"
#include "cairn/drivers/can/skid_steer_kinematics.h"
#include "cairn/drivers/can/track_encoder_config.h"

namespace cairn::drivers {

struct TrackCommandEncoding {
  CanSignalSpec left;   // scale: m/s per raw count
  CanSignalSpec right;
};

struct TrackCommandFrames {
  std::array<CanFrame, 2> frames{};
  std::size_t count = 0;    // 1 when both signals share an id, else 2
  bool saturated = false;   // a speed did not fit its field
};

// RPDO preset: reuses the node ids / mechanics / inversion of a CanopenTpdoPreset; pdo_number 1..4.
TrackCommandEncoding make_canopen_rpdo_command(const CanopenTpdoPreset& mechanics, unsigned rpdo_number);

// RPDO n of the motor controllers a TPDO-preset encoder config reads (its node ids; the scale and sign
// of its velocity signals, so commands and feedback share units). Throws std::invalid_argument for a
// config without CANopen supervision (a custom layout has no node ids: give the encoding).
TrackCommandEncoding canopen_rpdo_command_for(const TrackEncoderConfig& encoders, unsigned rpdo_number);

// Throws std::invalid_argument for invalid signals or two overlapping signals in one frame.
void validate(const TrackCommandEncoding& encoding);

// Frames carrying `speeds`. Error only for a non-finite speed (nothing to send: the caller should send
// zero instead).
Result<TrackCommandFrames> encode_track_command(const TrackCommandEncoding& encoding, TrackSpeeds speeds);

TrackCommandEncoding read_track_command_encoding(ConfigMap& map);

// The speeds one received frame commands: a side is set when the frame carries its signal. An error
// when a matching frame is too short for its signal; a frame of another id gives neither side.
struct DecodedTrackCommand {
  std::optional<double> left_m_s;
  std::optional<double> right_m_s;
};
Result<DecodedTrackCommand> decode_track_command_frame(const TrackCommandEncoding& encoding, const CanFrame& frame);

}  // namespace cairn::drivers
