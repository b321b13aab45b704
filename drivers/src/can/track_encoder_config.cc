#include "cairn/drivers/can/track_encoder_config.h"

#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cairn/drivers/can/canopen_cob_id.h"

namespace cairn::drivers {
namespace {

CanSignalSpec int32_le_signal(std::uint32_t cob_id, int offset, double scale, bool counter_wrap) {
  CanSignalSpec spec;
  spec.can_id = cob_id;
  spec.offset_bytes = static_cast<std::uint8_t>(offset);
  spec.length_bytes = 4;
  spec.byte_order = ByteOrder::kLittleEndian;
  spec.is_signed = true;
  spec.scale = scale;
  spec.counter_wrap = counter_wrap;
  return spec;
}

std::uint32_t read_can_id(ConfigMap& map, bool extended) {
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
    map.fail_at("id", "CAN id '" + text + "' is not a number", "hex (0x181) or decimal");
  }
  const std::uint32_t limit = extended ? kCanEffMask : kCanSffMask;
  if (id > limit) {
    map.fail_at("id", "CAN id " + text + " is above " + (extended ? "0x1FFFFFFF" : "0x7FF (set extended: true for 29-bit ids)"),
                extended ? "0..0x1FFFFFFF" : "0..0x7FF");
  }
  return id;
}

CanSignalSpec read_signal(ConfigMap& map, bool with_scale) {
  CanSignalSpec spec;
  spec.extended = map.optional<bool>("extended", false);
  spec.can_id = read_can_id(map, spec.extended);
  spec.offset_bytes = map.required<std::uint8_t>("offset_bytes", Range<std::uint8_t>{0, 63});
  spec.length_bytes = map.optional<std::uint8_t>("length_bytes", 4, Range<std::uint8_t>{1, 8});
  if (spec.offset_bytes + spec.length_bytes > 64) map.fail_at("length_bytes", "signal ends beyond byte 63");
  spec.byte_order = map.optional_enum<ByteOrder>("byte_order", ByteOrder::kLittleEndian,
                                                 {{"little", ByteOrder::kLittleEndian}, {"big", ByteOrder::kBigEndian}});
  spec.is_signed = map.optional<bool>("signed", true);
  if (with_scale) {
    spec.scale = map.required<double>("scale");
    if (!std::isfinite(spec.scale) || spec.scale == 0.0) map.fail_at("scale", "scale must be non-zero", "m/s per count");
  }
  spec.counter_wrap = map.optional<bool>("counter_wrap", !with_scale);
  return spec;
}

TrackEncoderSide read_side(ConfigMap map) {
  TrackEncoderSide side;
  ConfigMap velocity = map.required_map("velocity");
  side.velocity = read_signal(velocity, true);
  if (auto position = map.optional_map("position")) side.position = read_signal(*position, false);
  return side;
}

}  // namespace

double canopen_velocity_m_s_per_count(const CanopenTpdoPreset& preset) {
  const double circumference = 2.0 * std::numbers::pi * preset.sprocket_radius_m;
  if (preset.velocity_unit == CanopenVelocityUnit::kMotorRpm) return circumference / (60.0 * preset.gear_ratio);
  return circumference / (preset.counts_per_motor_rev * preset.gear_ratio);
}

TrackEncoderConfig make_canopen_tpdo_config(const CanopenTpdoPreset& preset) {
  const auto check_node = [](std::uint8_t id, const char* which) {
    if (id < 1 || id > 127) throw std::invalid_argument(std::string(which) + " node id outside 1..127");
  };
  check_node(preset.left_node_id, "left");
  check_node(preset.right_node_id, "right");
  if (preset.left_node_id == preset.right_node_id) throw std::invalid_argument("left and right node ids are equal");
  if (preset.tpdo_number < 1 || preset.tpdo_number > 4) throw std::invalid_argument("tpdo must be 1..4");
  if (preset.velocity_offset_bytes < 0 || preset.velocity_offset_bytes > 4) {
    throw std::invalid_argument("velocity_offset_bytes must be 0..4 (INTEGER32 in an 8-byte PDO)");
  }
  if (preset.position_offset_bytes < -1 || preset.position_offset_bytes > 4) {
    throw std::invalid_argument("position_offset_bytes must be -1 (not mapped) or 0..4");
  }
  if (preset.position_offset_bytes >= 0 && std::abs(preset.position_offset_bytes - preset.velocity_offset_bytes) < 4) {
    throw std::invalid_argument("position and velocity overlap in the PDO");
  }
  const double scale = canopen_velocity_m_s_per_count(preset);
  if (!std::isfinite(scale) || scale <= 0.0 || preset.sprocket_radius_m <= 0.0) {
    throw std::invalid_argument("counts_per_motor_rev, gear_ratio and sprocket_radius_m must be positive");
  }
  if (preset.heartbeat_timeout <= Duration()) throw std::invalid_argument("heartbeat timeout must be positive");
  TrackEncoderConfig config;
  const auto side = [&](std::uint8_t node, bool inverted) {
    TrackEncoderSide s;
    const std::uint32_t cob = canopen_tpdo_cob_id(preset.tpdo_number, node);
    s.velocity = int32_le_signal(cob, preset.velocity_offset_bytes, inverted ? -scale : scale, false);
    if (preset.position_offset_bytes >= 0) s.position = int32_le_signal(cob, preset.position_offset_bytes, 1.0, true);
    return s;
  };
  config.left = side(preset.left_node_id, preset.left_inverted);
  config.right = side(preset.right_node_id, preset.right_inverted);
  config.canopen = CanopenSupervision{preset.left_node_id, preset.right_node_id, preset.heartbeat_timeout,
                                      preset.sync_timestamps};
  return config;
}

TrackEncoderConfig read_track_encoder_config(ConfigMap& map) {
  const std::string preset_name = map.required_choice("preset", {"canopen_tpdo", "custom"});
  if (preset_name == "custom") {
    TrackEncoderConfig config;
    config.left = read_side(map.required_map("left"));
    config.right = read_side(map.required_map("right"));
    return config;
  }
  ConfigMap c = map.required_map("canopen_tpdo");
  CanopenTpdoPreset preset;
  preset.left_node_id = c.required<std::uint8_t>("left_node_id", Range<std::uint8_t>{1, 127});
  preset.right_node_id = c.required<std::uint8_t>("right_node_id", Range<std::uint8_t>{1, 127});
  if (preset.left_node_id == preset.right_node_id) c.fail_at("right_node_id", "left and right node ids are equal");
  preset.tpdo_number = c.optional<std::uint8_t>("tpdo", 1, Range<std::uint8_t>{1, 4});
  preset.position_offset_bytes = c.optional<std::int32_t>("position_offset_bytes", 0, Range<std::int32_t>{-1, 4});
  preset.velocity_offset_bytes = c.optional<std::int32_t>("velocity_offset_bytes", 4, Range<std::int32_t>{0, 4});
  if (preset.position_offset_bytes >= 0 && std::abs(preset.position_offset_bytes - preset.velocity_offset_bytes) < 4) {
    c.fail_at("velocity_offset_bytes", "position and velocity (4 bytes each) overlap in the PDO");
  }
  preset.velocity_unit = c.required_enum<CanopenVelocityUnit>(
      "velocity_unit", {{"counts_per_s", CanopenVelocityUnit::kCountsPerSecond}, {"rpm", CanopenVelocityUnit::kMotorRpm}});
  if (preset.velocity_unit == CanopenVelocityUnit::kCountsPerSecond) {
    preset.counts_per_motor_rev = c.required<double>("counts_per_motor_rev", Range<double>{0.0, 1e9, true});
  }
  preset.gear_ratio = c.required<double>("gear_ratio", Range<double>{0.0, 1e6, true});
  preset.sprocket_radius_m = c.required<double>("sprocket_radius_m", Range<double>{0.0, 10.0, true});
  preset.left_inverted = c.optional<bool>("left_inverted", false);
  preset.right_inverted = c.optional<bool>("right_inverted", false);
  preset.heartbeat_timeout =
      Duration::seconds(c.optional<double>("heartbeat_timeout_s", 0.2, Range<double>{0.0, 60.0, true}));
  preset.sync_timestamps = c.optional<bool>("sync_timestamps", true);
  return make_canopen_tpdo_config(preset);
}

TrackEncoderConfig load_track_encoder_config(const std::filesystem::path& path) {
  ConfigMap map = ConfigMap::load_file(path);
  TrackEncoderConfig config = read_track_encoder_config(map);
  map.finish();
  return config;
}

}  // namespace cairn::drivers
