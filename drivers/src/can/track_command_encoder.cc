#include "cairn/drivers/can/track_command_encoder.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cairn/drivers/can/canopen_cob_id.h"

namespace cairn::drivers {
namespace {

std::size_t signal_end(const CanSignalSpec& s) { return std::size_t{s.offset_bytes} + s.length_bytes; }

bool same_frame(const CanSignalSpec& a, const CanSignalSpec& b) { return a.can_id == b.can_id && a.extended == b.extended; }

CanFrame empty_frame(const CanSignalSpec& spec, std::size_t len) {
  CanFrame frame;
  frame.id = spec.can_id;
  frame.extended = spec.extended;
  frame.fd = len > kCanMaxData;
  frame.len = static_cast<std::uint8_t>(len);
  return frame;
}

std::int64_t to_raw(double speed_m_s, double scale) {
  const double raw = std::round(speed_m_s / scale);
  // Saturate before the cast (the cast of an out-of-range double is undefined); the field saturates again.
  if (raw >= 9.2e18) return INT64_MAX;
  if (raw <= -9.2e18) return INT64_MIN;
  return static_cast<std::int64_t>(raw);
}

std::uint32_t read_id(ConfigMap& map, bool extended) {
  const std::string text = map.required<std::string>("id");
  std::string_view digits(text);
  int base = 10;
  if (digits.starts_with("0x") || digits.starts_with("0X")) {
    digits.remove_prefix(2);
    base = 16;
  }
  std::uint32_t id = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), id, base);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size()) {
    map.fail_at("id", "CAN id '" + text + "' is not a number", "hex (0x201) or decimal");
  }
  if (id > (extended ? kCanEffMask : kCanSffMask)) map.fail_at("id", "CAN id " + text + " is out of range");
  return id;
}

CanSignalSpec read_command_signal(ConfigMap map) {
  CanSignalSpec spec;
  spec.extended = map.optional<bool>("extended", false);
  spec.can_id = read_id(map, spec.extended);
  spec.offset_bytes = map.required<std::uint8_t>("offset_bytes", Range<std::uint8_t>{0, 63});
  spec.length_bytes = map.optional<std::uint8_t>("length_bytes", 4, Range<std::uint8_t>{1, 8});
  if (spec.offset_bytes + spec.length_bytes > 64) map.fail_at("length_bytes", "signal ends beyond byte 63");
  spec.byte_order = map.optional_enum<ByteOrder>("byte_order", ByteOrder::kLittleEndian,
                                                 {{"little", ByteOrder::kLittleEndian}, {"big", ByteOrder::kBigEndian}});
  spec.is_signed = map.optional<bool>("signed", true);
  spec.scale = map.required<double>("scale");
  if (!std::isfinite(spec.scale) || spec.scale == 0.0) map.fail_at("scale", "scale must be non-zero", "m/s per count");
  return spec;
}

}  // namespace

TrackCommandEncoding make_canopen_rpdo_command(const CanopenTpdoPreset& mechanics, unsigned rpdo_number) {
  // 0x60FF:00 mapped first (0x60FF0020), in the velocity units of 0x606C, inversion sign included.
  return canopen_rpdo_command_for(make_canopen_tpdo_config(mechanics), rpdo_number);  // validates the mechanics
}

TrackCommandEncoding canopen_rpdo_command_for(const TrackEncoderConfig& encoders, unsigned rpdo_number) {
  if (rpdo_number < 1 || rpdo_number > 4) throw std::invalid_argument("rpdo must be 1..4");
  if (!encoders.canopen) {
    throw std::invalid_argument("the track encoders are not the canopen_tpdo preset: no node ids for RPDO commands");
  }
  const auto side = [&](std::uint8_t node, const CanSignalSpec& feedback) {
    CanSignalSpec spec;
    spec.can_id = canopen_rpdo_cob_id(rpdo_number, node);
    spec.offset_bytes = 0;
    spec.length_bytes = 4;
    spec.is_signed = true;
    spec.scale = feedback.scale;
    return spec;
  };
  return TrackCommandEncoding{side(encoders.canopen->left_node_id, encoders.left.velocity),
                              side(encoders.canopen->right_node_id, encoders.right.velocity)};
}

void validate(const TrackCommandEncoding& encoding) {
  for (const CanSignalSpec* spec : {&encoding.left, &encoding.right}) {
    if (auto ok = validate_signal_spec(*spec); !ok) throw std::invalid_argument("command signal: " + ok.error().message);
  }
  if (same_frame(encoding.left, encoding.right)) {
    const bool disjoint = signal_end(encoding.left) <= encoding.right.offset_bytes ||
                          signal_end(encoding.right) <= encoding.left.offset_bytes;
    if (!disjoint) throw std::invalid_argument("left and right command signals overlap in one frame");
  }
}

Result<TrackCommandFrames> encode_track_command(const TrackCommandEncoding& encoding, TrackSpeeds speeds) {
  if (!std::isfinite(speeds.left_m_s) || !std::isfinite(speeds.right_m_s)) return Error{"non-finite track speed"};
  TrackCommandFrames out;
  const auto length_for = [&](const CanSignalSpec& spec) {
    std::size_t len = signal_end(spec);
    if (same_frame(encoding.left, encoding.right)) len = std::max(signal_end(encoding.left), signal_end(encoding.right));
    if (len > kCanMaxData) {
      while (!is_valid_canfd_length(len)) ++len;
    }
    return len;
  };
  const auto put = [&](CanFrame& frame, const CanSignalSpec& spec, double speed) -> Result<void> {
    auto saturated = write_signal_raw(spec, to_raw(speed, spec.scale), std::span(frame.data.data(), frame.len));
    if (!saturated) return saturated.error();
    out.saturated = out.saturated || *saturated;
    return {};
  };
  out.frames[0] = empty_frame(encoding.left, length_for(encoding.left));
  if (auto ok = put(out.frames[0], encoding.left, speeds.left_m_s); !ok) return ok.error();
  if (same_frame(encoding.left, encoding.right)) {
    if (auto ok = put(out.frames[0], encoding.right, speeds.right_m_s); !ok) return ok.error();
    out.count = 1;
  } else {
    out.frames[1] = empty_frame(encoding.right, length_for(encoding.right));
    if (auto ok = put(out.frames[1], encoding.right, speeds.right_m_s); !ok) return ok.error();
    out.count = 2;
  }
  return out;
}

Result<DecodedTrackCommand> decode_track_command_frame(const TrackCommandEncoding& encoding, const CanFrame& frame) {
  DecodedTrackCommand out;
  const auto read = [&](const CanSignalSpec& spec, std::optional<double>& speed) -> Result<void> {
    if (!signal_matches(spec, frame)) return {};
    auto raw = read_signal_raw(spec, std::span<const std::uint8_t>(frame.data.data(), frame.len));
    if (!raw) return raw.error();
    speed = static_cast<double>(*raw) * spec.scale;
    return {};
  };
  if (auto ok = read(encoding.left, out.left_m_s); !ok) return ok.error();
  if (auto ok = read(encoding.right, out.right_m_s); !ok) return ok.error();
  return out;
}

TrackCommandEncoding read_track_command_encoding(ConfigMap& map) {
  const std::string preset_name = map.required_choice("preset", {"canopen_rpdo", "custom"});
  if (preset_name == "custom") {
    TrackCommandEncoding encoding{read_command_signal(map.required_map("left")),
                                  read_command_signal(map.required_map("right"))};
    try {
      validate(encoding);
    } catch (const std::invalid_argument& e) {
      map.fail(e.what());
    }
    return encoding;
  }
  ConfigMap c = map.required_map("canopen_rpdo");
  CanopenTpdoPreset mechanics;
  mechanics.left_node_id = c.required<std::uint8_t>("left_node_id", Range<std::uint8_t>{1, 127});
  mechanics.right_node_id = c.required<std::uint8_t>("right_node_id", Range<std::uint8_t>{1, 127});
  if (mechanics.left_node_id == mechanics.right_node_id) c.fail_at("right_node_id", "left and right node ids are equal");
  const unsigned rpdo = c.optional<std::uint8_t>("rpdo", 1, Range<std::uint8_t>{1, 4});
  mechanics.velocity_unit = c.required_enum<CanopenVelocityUnit>(
      "velocity_unit", {{"counts_per_s", CanopenVelocityUnit::kCountsPerSecond}, {"rpm", CanopenVelocityUnit::kMotorRpm}});
  if (mechanics.velocity_unit == CanopenVelocityUnit::kCountsPerSecond) {
    mechanics.counts_per_motor_rev = c.required<double>("counts_per_motor_rev", Range<double>{0.0, 1e9, true});
  }
  mechanics.gear_ratio = c.required<double>("gear_ratio", Range<double>{0.0, 1e6, true});
  mechanics.sprocket_radius_m = c.required<double>("sprocket_radius_m", Range<double>{0.0, 10.0, true});
  mechanics.left_inverted = c.optional<bool>("left_inverted", false);
  mechanics.right_inverted = c.optional<bool>("right_inverted", false);
  return make_canopen_rpdo_command(mechanics, rpdo);
}

}  // namespace cairn::drivers
