#include "cairn/daemon/profile.h"

#include <arpa/inet.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string_view>
#include <utility>

#include "cairn/core/config_reader.h"

namespace cairn::daemon {
bool is_velodyne(DeviceKind device) {
  return device == DeviceKind::kVelodyneVlp16 || device == DeviceKind::kVelodyneVlp32c ||
         device == DeviceKind::kVelodyneHdl32e;
}

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr std::string_view kTransportKeys[] = {"udp", "serial", "can", "v4l2", "gpio", "replay_only"};
constexpr const char* kTransportChoice = "exactly one of: udp, serial, can, v4l2, gpio, replay_only: true";
// The speeds termios(3) can set without BOTHER (<asm-generic/termbits.h>).
constexpr std::uint32_t kStandardBaudRates[] = {9600,    19200,   38400,   57600,   115200,  230400,
                                                 460800,  500000,  576000,  921600,  1000000, 1152000,
                                                 1500000, 2000000, 2500000, 3000000, 3500000, 4000000};

bool is_identifier(std::string_view text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

bool is_frame_name(std::string_view text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::string quote(std::string_view text) { return "'" + std::string(text) + "'"; }

std::string format_number(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

TransportKind transport_for(DeviceKind device) {
  switch (device) {
    case DeviceKind::kVelodyneVlp16:
    case DeviceKind::kVelodyneVlp32c:
    case DeviceKind::kVelodyneHdl32e:
    case DeviceKind::kOuster: return TransportKind::kUdp;
    case DeviceKind::kXsensMti:
    case DeviceKind::kTiMmwaveRadar:
    case DeviceKind::kSafecastBgeigie: return TransportKind::kSerial;
    case DeviceKind::kCanopenTrackEncoders: return TransportKind::kCan;
    case DeviceKind::kV4l2Camera: return TransportKind::kV4l2;
    case DeviceKind::kGpioIndexPulse: return TransportKind::kGpio;
    case DeviceKind::kCarmenLaserLog: return TransportKind::kReplayOnly;
  }
  return TransportKind::kUdp;
}

TransportKind transport_from_key(std::string_view key) {
  if (key == "udp") return TransportKind::kUdp;
  if (key == "serial") return TransportKind::kSerial;
  if (key == "can") return TransportKind::kCan;
  if (key == "v4l2") return TransportKind::kV4l2;
  if (key == "gpio") return TransportKind::kGpio;
  return TransportKind::kReplayOnly;
}

bool carries_imu(const SourceOptions& source) {
  if (source.device == DeviceKind::kXsensMti) return true;
  return std::any_of(source.udp.streams.begin(), source.udp.streams.end(),
                     [](const UdpStreamOptions& stream) { return stream.name == "imu"; });
}

bool has_lidar_data(const SourceOptions& source) {
  if (source.device == DeviceKind::kCarmenLaserLog || is_velodyne(source.device)) return true;
  if (source.device != DeviceKind::kOuster) return false;
  return std::any_of(source.udp.streams.begin(), source.udp.streams.end(),
                     [](const UdpStreamOptions& stream) { return stream.name == "data"; });
}

// Why a source must never drop, or nullptr.
const char* never_drop_reason(const SourceOptions& source) {
  if (carries_imu(source)) {
    return "carries IMU samples: drop_oldest would silently discard samples the estimator integrates, so a gap "
           "corrupts the motion prediction and the deskewing of every sweep";
  }
  if (source.device == DeviceKind::kCanopenTrackEncoders) {
    return "carries track encoder counts: drop_oldest would silently lose odometry increments, which are "
           "differences between consecutive frames and cannot be recovered";
  }
  if (source.device == DeviceKind::kGpioIndexPulse) {
    return "carries the actuator index pulse: a dropped pulse loses a turn of the actuator angle and every "
           "point of that sweep lands at a wrong angle";
  }
  return nullptr;
}

Rigid3d read_pose(ConfigMap& map) {
  const std::array<double, 3> t = map.optional_array<double, 3>("translation_m", {0.0, 0.0, 0.0}, {-100.0, 100.0});
  const std::array<double, 3> rpy =
      map.optional_array<double, 3>("rotation_rpy_deg", {0.0, 0.0, 0.0}, {-360.0, 360.0});
  return Rigid3d::from_translation_rpy(Eigen::Vector3d(t[0], t[1], t[2]), rpy[0] * kDegToRad, rpy[1] * kDegToRad,
                                       rpy[2] * kDegToRad);
}

std::string read_absolute_path(ConfigMap& map, std::string_view key, std::string_view example) {
  std::string path = map.required<std::string>(key);
  if (path.empty() || path.front() != '/') {
    map.fail_at(key, "bad path " + quote(path) + " for " + map.describe(key),
                "an absolute path such as " + std::string(example));
  }
  return path;
}

// The handles needed after parsing, for cross-field checks with positions.
struct SourceNodes {
  ConfigMap map;
  std::vector<ConfigMap> streams;
  std::optional<ConfigMap> actuated_mount;
};

UdpTransportOptions read_udp(ConfigMap map, DeviceKind device, std::vector<ConfigMap>& stream_maps) {
  UdpTransportOptions udp;
  udp.bind_address = map.optional<std::string>("bind_address", udp.bind_address);
  {
    unsigned char address[16];
    if (inet_pton(AF_INET, udp.bind_address.c_str(), address) != 1 &&
        inet_pton(AF_INET6, udp.bind_address.c_str(), address) != 1) {
      map.fail_at("bind_address", "bad bind address " + quote(udp.bind_address),
                  "an IPv4 or IPv6 address such as 0.0.0.0");
    }
  }
  udp.receive_buffer_bytes =
      map.optional<std::uint32_t>("receive_buffer_bytes", udp.receive_buffer_bytes, {4096, 1U << 30});
  udp.max_payload_bytes = map.optional<std::uint32_t>("max_payload_bytes", udp.max_payload_bytes, {1, 65507});

  const std::vector<std::string_view> allowed_streams =
      is_velodyne(device) ? std::vector<std::string_view>{"data", "position"}
                          : std::vector<std::string_view>{"data", "imu"};
  std::string allowed_text;
  for (std::string_view name : allowed_streams) allowed_text += (allowed_text.empty() ? "" : ", ") + std::string(name);

  stream_maps = map.required_map_list("streams");
  for (ConfigMap& stream_map : stream_maps) {
    UdpStreamOptions stream;
    stream.name = stream_map.required<std::string>("name");
    if (std::find(allowed_streams.begin(), allowed_streams.end(), stream.name) == allowed_streams.end()) {
      stream_map.fail_at("name", "bad stream name " + quote(stream.name) + " for a " + to_string(device) + " source",
                         "one of: " + allowed_text);
    }
    for (const UdpStreamOptions& earlier : udp.streams) {
      if (earlier.name == stream.name) {
        stream_map.fail_at("name", "duplicate stream name " + quote(stream.name) + " in " + map.path(),
                           "each stream once per source");
      }
    }
    stream.port = stream_map.required<std::uint16_t>("port", {1, 65535});
    udp.streams.push_back(std::move(stream));
  }
  if (is_velodyne(device) &&
      std::none_of(udp.streams.begin(), udp.streams.end(), [](const UdpStreamOptions& s) { return s.name == "data"; })) {
    map.fail_at("streams", "a " + std::string(to_string(device)) + " source needs a 'data' stream",
                "streams with name: data (port 2368 by default) and optionally name: position (8308)");
  }
  return udp;
}

SerialTransportOptions read_serial(ConfigMap map) {
  SerialTransportOptions serial;
  serial.device_path = read_absolute_path(map, "device_path", "/dev/ttyUSB0");
  serial.baud_rate = map.optional<std::uint32_t>("baud_rate", serial.baud_rate, {9600, 4000000});
  if (std::find(std::begin(kStandardBaudRates), std::end(kStandardBaudRates), serial.baud_rate) ==
      std::end(kStandardBaudRates)) {
    std::string allowed;
    for (std::uint32_t rate : kStandardBaudRates) allowed += (allowed.empty() ? "" : ", ") + std::to_string(rate);
    map.fail_at("baud_rate", "baud rate " + std::to_string(serial.baud_rate) + " for " + map.describe("baud_rate") +
                                 " is not a standard termios speed",
                "one of: " + allowed);
  }
  serial.read_chunk_bytes = map.optional<std::uint32_t>("read_chunk_bytes", serial.read_chunk_bytes, {1, 1U << 20});
  return serial;
}

CanTransportOptions read_can(ConfigMap map, const std::string& source_name) {
  CanTransportOptions can;
  constexpr const char* kCanChoice =
      "exactly one of: interface: can0 (SocketCAN) or candump_stream: /run/cairn/tracks.candump";
  const bool has_interface = map.has("interface");
  const bool has_stream = map.has("candump_stream");
  if (has_interface && has_stream) {
    const ConfigMark a = map.key_mark("interface");
    const ConfigMark b = map.key_mark("candump_stream");
    const bool stream_later = std::pair(b.line, b.column) > std::pair(a.line, a.column);
    throw ConfigError(stream_later ? b : a,
                      "source " + quote(source_name) + " (" + map.path() + ") has both 'interface' and 'candump_stream'",
                      kCanChoice);
  }
  if (!has_interface && !has_stream) {
    map.fail("source " + quote(source_name) + " (" + map.path() + ") has neither 'interface' nor 'candump_stream'",
             kCanChoice);
  }
  can.fd_frames = map.optional<bool>("fd_frames", can.fd_frames);
  if (has_stream) {
    can.candump_stream_path = read_absolute_path(map, "candump_stream", "/run/cairn/tracks.candump");
    return can;
  }
  can.interface_name = map.required<std::string>("interface");
  const bool valid = !can.interface_name.empty() && can.interface_name.size() <= 15 &&
                     std::all_of(can.interface_name.begin(), can.interface_name.end(), [](char c) {
                       return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                              c == '_' || c == '-' || c == '.';
                     });
  if (!valid) {
    map.fail_at("interface", "bad network interface name " + quote(can.interface_name),
                "a Linux interface name of 1 to 15 characters such as can0 or vcan0");
  }
  return can;
}

V4l2TransportOptions read_v4l2(ConfigMap map) {
  V4l2TransportOptions v4l2;
  v4l2.device_path = read_absolute_path(map, "device_path", "/dev/video0");
  v4l2.width = map.optional<std::uint32_t>("width", v4l2.width, {1, 16384});
  v4l2.height = map.optional<std::uint32_t>("height", v4l2.height, {1, 16384});
  v4l2.frame_rate_hz = map.optional<double>("frame_rate_hz", v4l2.frame_rate_hz, {0.0, 1000.0, true});
  v4l2.pixel_format = map.optional<std::string>("pixel_format", v4l2.pixel_format);
  if (v4l2.pixel_format.size() != 4 ||
      !std::all_of(v4l2.pixel_format.begin(), v4l2.pixel_format.end(), [](char c) { return c > ' ' && c <= '~'; })) {
    map.fail_at("pixel_format", "bad pixel format " + quote(v4l2.pixel_format),
                "a four-character code such as YUYV or MJPG");
  }
  return v4l2;
}

GpioTransportOptions read_gpio(ConfigMap map) {
  GpioTransportOptions gpio;
  gpio.chip = map.optional<std::string>("chip", gpio.chip);
  if (gpio.chip.empty()) map.fail_at("chip", "empty GPIO chip name", "a chip such as gpiochip0");
  gpio.line = map.optional<std::uint32_t>("line", gpio.line, {0, 65535});
  gpio.edge = map.optional_choice("edge", gpio.edge, {"rising", "falling", "both"});
  return gpio;
}

ActuatorEncoderOptions read_actuator_encoder(ConfigMap map) {
  ActuatorEncoderOptions encoder;
  drivers::CanSignalSpec& signal = encoder.signal;
  signal.extended = map.optional<bool>("extended", signal.extended);
  signal.can_id = map.required<std::uint32_t>("id", {0, signal.extended ? 0x1FFFFFFFU : 0x7FFU});
  signal.offset_bytes = map.required<std::uint8_t>("offset_bytes", {0, 63});
  signal.length_bytes = map.optional<std::uint8_t>("length_bytes", signal.length_bytes, {1, 8});
  if (signal.offset_bytes + signal.length_bytes > 64) map.fail_at("length_bytes", "signal ends beyond byte 63");
  signal.byte_order = map.optional_enum<drivers::ByteOrder>(
      "byte_order", drivers::ByteOrder::kLittleEndian,
      {{"little", drivers::ByteOrder::kLittleEndian}, {"big", drivers::ByteOrder::kBigEndian}});
  signal.is_signed = map.optional<bool>("signed", false);
  signal.counter_wrap = false;
  encoder.counts_per_turn = map.required<double>("counts_per_turn", {0.0, 1.0e12, true});
  return encoder;
}

ActuatedMountOptions read_actuated_mount(ConfigMap map) {
  ActuatedMountOptions mount;
  mount.tilt_deg = map.optional<double>("tilt_deg", mount.tilt_deg, {0.0, 90.0});
  mount.nominal_rate_hz = map.optional<double>("nominal_rate_hz", mount.nominal_rate_hz, {0.0, 20.0, true});
  mount.angle_source =
      map.optional_choice("angle_source", mount.angle_source, {"gpio_index_pulse", "can_encoder", "constant_speed"});
  if (mount.angle_source == "constant_speed") {
    if (map.has("index_source")) {
      map.fail_at("index_source", "index_source is meaningless with angle_source: constant_speed",
                  "no index_source, or angle_source: gpio_index_pulse | can_encoder");
    }
  } else {
    mount.index_source = map.required<std::string>("index_source");
  }
  mount.sweep_turns = map.optional<double>("sweep_turns", mount.sweep_turns);
  if (mount.sweep_turns != 0.5 && mount.sweep_turns != 1.0) {
    map.fail_at("sweep_turns", "bad value " + format_number(mount.sweep_turns) + " for " + map.describe("sweep_turns"),
                "0.5 (a sweep per half turn) or 1 (a sweep per full turn)");
  }
  if (std::optional<ConfigMap> actuator = map.optional_map("actuator")) mount.T_base_actuator = read_pose(*actuator);
  if (std::optional<ConfigMap> encoder = map.optional_map("encoder")) {
    if (mount.angle_source != "can_encoder") {
      map.fail_at("encoder", "encoder applies only to angle_source: can_encoder", "no encoder, or angle_source: can_encoder");
    }
    mount.encoder = read_actuator_encoder(*encoder);
  } else if (mount.angle_source == "can_encoder") {
    map.fail("actuated_mount with angle_source: can_encoder (" + map.path() + ") has no encoder",
             "encoder: {id: 0x1A1, offset_bytes: 0, length_bytes: 2, signed: false, counts_per_turn: 4096}");
  }
  return mount;
}

LidarOptions read_lidar(ConfigMap map) {
  LidarOptions lidar;
  lidar.min_range_m = map.optional<double>("min_range_m", lidar.min_range_m, {0.0, 1000.0});
  lidar.max_range_m = map.optional<double>("max_range_m", lidar.max_range_m, {0.0, 1000.0, true});
  if (lidar.max_range_m <= lidar.min_range_m) {
    map.fail_at(map.has("max_range_m") ? "max_range_m" : "min_range_m",
                "max_range_m " + format_number(lidar.max_range_m) + " is not above min_range_m " +
                    format_number(lidar.min_range_m) + " in " + map.path(),
                "min_range_m < max_range_m");
  }
  lidar.sweep_cut = map.optional_choice("sweep_cut", lidar.sweep_cut, {"azimuth", "time"});
  if (lidar.sweep_cut == "azimuth") {
    lidar.sweep_cut_azimuth_deg =
        map.optional<double>("sweep_cut_azimuth_deg", lidar.sweep_cut_azimuth_deg, {0.0, 360.0});
    if (map.has("sweep_window_s")) {
      map.fail_at("sweep_window_s", "sweep_window_s applies only to sweep_cut: time",
                  "sweep_cut_azimuth_deg with sweep_cut: azimuth");
    }
  } else {
    lidar.sweep_window_s = map.optional<double>("sweep_window_s", lidar.sweep_window_s, {0.0, 10.0, true});
    if (map.has("sweep_cut_azimuth_deg")) {
      map.fail_at("sweep_cut_azimuth_deg", "sweep_cut_azimuth_deg applies only to sweep_cut: azimuth",
                  "sweep_window_s with sweep_cut: time");
    }
  }
  return lidar;
}

SourceOptions read_source(ConfigMap& map, SourceNodes& nodes) {
  SourceOptions source;
  source.name = map.required<std::string>("name");
  if (!is_identifier(source.name)) {
    map.fail_at("name", "bad source name " + quote(source.name) + " in " + map.path(),
                "lower-case letters, digits and '_' ([a-z0-9_]+)");
  }
  source.device = map.required_enum<DeviceKind>(
      "device", {{"velodyne_vlp16", DeviceKind::kVelodyneVlp16},
                 {"velodyne_vlp32c", DeviceKind::kVelodyneVlp32c},
                 {"velodyne_hdl32e", DeviceKind::kVelodyneHdl32e},
                 {"ouster", DeviceKind::kOuster},
                 {"xsens_mti", DeviceKind::kXsensMti},
                 {"canopen_track_encoders", DeviceKind::kCanopenTrackEncoders},
                 {"ti_mmwave_radar", DeviceKind::kTiMmwaveRadar},
                 {"v4l2_camera", DeviceKind::kV4l2Camera},
                 {"gpio_index_pulse", DeviceKind::kGpioIndexPulse},
                 {"carmen_laser_log", DeviceKind::kCarmenLaserLog},
                 {"safecast_bgeigie", DeviceKind::kSafecastBgeigie}});

  // Exactly one transport block.
  std::vector<std::string_view> present;
  for (std::string_view key : kTransportKeys) {
    if (map.has(key)) present.push_back(key);
  }
  if (present.empty()) {
    map.fail("source " + quote(source.name) + " (" + map.path() + ") has no transport", kTransportChoice);
  }
  if (present.size() > 1) {
    std::sort(present.begin(), present.end(), [&map](std::string_view a, std::string_view b) {
      const ConfigMark ma = map.key_mark(a);
      const ConfigMark mb = map.key_mark(b);
      return std::pair(ma.line, ma.column) < std::pair(mb.line, mb.column);
    });
    throw ConfigError(map.key_mark(present[1]),
                      "source " + quote(source.name) + " (" + map.path() + ") has two transports, " +
                          quote(present[0]) + " and " + quote(present[1]),
                      kTransportChoice);
  }
  const std::string_view transport_key = present.front();
  source.transport = transport_from_key(transport_key);
  const TransportKind wanted = transport_for(source.device);
  if (source.transport != wanted) {
    throw ConfigError(map.key_mark(transport_key),
                      "device " + std::string(to_string(source.device)) + " cannot use transport " +
                          quote(transport_key) + " (source " + quote(source.name) + ")",
                      std::string(wanted == TransportKind::kReplayOnly ? "replay_only: true" : to_string(wanted)) +
                          " for " + to_string(source.device));
  }
  switch (source.transport) {
    case TransportKind::kUdp: source.udp = read_udp(map.required_map("udp"), source.device, nodes.streams); break;
    case TransportKind::kSerial: source.serial = read_serial(map.required_map("serial")); break;
    case TransportKind::kCan: source.can = read_can(map.required_map("can"), source.name); break;
    case TransportKind::kV4l2: source.v4l2 = read_v4l2(map.required_map("v4l2")); break;
    case TransportKind::kGpio: source.gpio = read_gpio(map.required_map("gpio")); break;
    case TransportKind::kReplayOnly:
      if (!map.required<bool>("replay_only")) {
        map.fail_at("replay_only", "replay_only: false declares no transport", "replay_only: true");
      }
      break;
  }

  source.expected_rate_hz = map.optional<double>("expected_rate_hz", source.expected_rate_hz, {0.0, 1.0e6});
  source.critical = map.optional<bool>("critical", source.critical);

  const char* no_drop = never_drop_reason(source);
  source.queue.overflow = no_drop != nullptr ? OverflowPolicy::kNeverDrop : OverflowPolicy::kDropOldest;
  if (std::optional<ConfigMap> queue = map.optional_map("queue")) {
    source.queue.depth = queue->optional<std::uint32_t>("depth", source.queue.depth, {1, 1U << 24});
    source.queue.overflow = queue->optional_enum<OverflowPolicy>(
        "overflow", source.queue.overflow,
        {{"drop_oldest", OverflowPolicy::kDropOldest}, {"never_drop", OverflowPolicy::kNeverDrop}});
    if (no_drop != nullptr && source.queue.overflow == OverflowPolicy::kDropOldest) {
      queue->fail_at("overflow", "source " + quote(source.name) + " " + no_drop,
                     "overflow: never_drop (a full queue then raises an alarm instead of losing data)");
    }
  }

  if (std::optional<ConfigMap> mount = map.optional_map("mount")) source.T_base_sensor = read_pose(*mount);

  nodes.actuated_mount = map.optional_map("actuated_mount");
  if (nodes.actuated_mount) {
    if (!has_lidar_data(source) || source.device == DeviceKind::kCarmenLaserLog) {
      throw ConfigError(map.key_mark("actuated_mount"),
                        "actuated_mount on source " + quote(source.name) + ", which is not a 3D lidar",
                        "actuated_mount only on velodyne_* or ouster sources with a data stream");
    }
    source.actuated_mount = read_actuated_mount(*nodes.actuated_mount);
  }

  std::optional<ConfigMap> lidar = map.optional_map("lidar");
  if (lidar) {
    if (!has_lidar_data(source)) {
      throw ConfigError(map.key_mark("lidar"), "lidar options on source " + quote(source.name) + ", which is not a lidar",
                        "lidar only on velodyne_*, ouster (with a data stream) or carmen_laser_log sources");
    }
    source.lidar = read_lidar(*lidar);
  } else if (has_lidar_data(source)) {
    source.lidar = LidarOptions{};
  }

  if (std::optional<ConfigMap> ouster = map.optional_map("ouster")) {
    if (source.device != DeviceKind::kOuster || !has_lidar_data(source)) {
      throw ConfigError(map.key_mark("ouster"), "ouster options on source " + quote(source.name) +
                                                    ", which is not an ouster source with a data stream",
                        "ouster only on ouster sources with a data stream");
    }
    OusterSourceOptions o;
    o.metadata_path = ouster->required<std::string>("metadata_path");
    if (o.metadata_path.empty()) ouster->fail_at("metadata_path", "empty metadata_path", "the sensor metadata JSON file");
    source.ouster = std::move(o);
  }
  if (std::optional<ConfigMap> xsens = map.optional_map("xsens")) {
    if (source.device != DeviceKind::kXsensMti) {
      throw ConfigError(map.key_mark("xsens"), "xsens options on source " + quote(source.name) + ", which is a " +
                                                   to_string(source.device) + " source",
                        "xsens only on xsens_mti sources");
    }
    XsensSourceOptions& x = source.xsens;
    x.imu_rate_hz = xsens->optional<std::uint16_t>("imu_rate_hz", x.imu_rate_hz, {0, 2000});
    x.ack_timeout_s = xsens->optional<double>("ack_timeout_s", x.ack_timeout_s, {0.0, 10.0, true});
    x.attempts = xsens->optional<std::int32_t>("attempts", x.attempts, {1, 20});
  }
  if (std::optional<ConfigMap> tracks = map.optional_map("track_encoders")) {
    if (source.device != DeviceKind::kCanopenTrackEncoders) {
      throw ConfigError(map.key_mark("track_encoders"), "track_encoders on source " + quote(source.name) +
                                                            ", which is a " + to_string(source.device) + " source",
                        "track_encoders only on canopen_track_encoders sources");
    }
    source.track_encoders = drivers::read_track_encoder_config(*tracks);
  }
  return source;
}

std::string stream_place(const SourceNodes& nodes, std::size_t stream_index) {
  return nodes.streams[stream_index].path();
}

void check_cross_fields(const RobotProfile& profile, std::vector<SourceNodes>& nodes) {
  const std::vector<SourceOptions>& sources = profile.sources;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (sources[j].name == sources[i].name) {
        nodes[i].map.fail_at("name",
                             "duplicate source name " + quote(sources[i].name) + " (also " + nodes[j].map.path() +
                                 ", line " + std::to_string(nodes[j].map.value_mark("name").line) + ")",
                             "a unique name per source");
      }
    }
  }

  // UDP ports, across all sources and streams.
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (sources[i].transport != TransportKind::kUdp) continue;
    for (std::size_t s = 0; s < sources[i].udp.streams.size(); ++s) {
      const std::uint16_t port = sources[i].udp.streams[s].port;
      for (std::size_t j = 0; j <= i; ++j) {
        if (sources[j].transport != TransportKind::kUdp) continue;
        const std::size_t end = j == i ? s : sources[j].udp.streams.size();
        for (std::size_t t = 0; t < end; ++t) {
          if (sources[j].udp.streams[t].port != port) continue;
          nodes[i].streams[s].fail_at("port",
                                      "UDP port " + std::to_string(port) + " of " + stream_place(nodes[i], s) +
                                          " is already used by " + stream_place(nodes[j], t) + " (source " +
                                          quote(sources[j].name) + ", stream " +
                                          quote(sources[j].udp.streams[t].name) + ")",
                                      "a distinct port for every UDP stream of the profile");
        }
      }
    }
  }

  for (std::size_t i = 0; i < sources.size(); ++i) {
    const SourceOptions& source = sources[i];
    if (source.critical && source.expected_rate_hz <= 0.0) {
      const ConfigMark where =
          nodes[i].map.has("expected_rate_hz") ? nodes[i].map.value_mark("expected_rate_hz") : nodes[i].map.mark();
      throw ConfigError(where,
                        "critical source " + quote(source.name) +
                            " has no expected_rate_hz, so its liveness cannot be monitored",
                        "expected_rate_hz > 0, or critical: false");
    }
    if (!source.actuated_mount) continue;
    const ActuatedMountOptions& mount = *source.actuated_mount;
    ConfigMap& mount_map = *nodes[i].actuated_mount;
    if (!mount.index_source.empty()) {
      const SourceOptions* index = profile.find_source(mount.index_source);
      if (index == nullptr) {
        std::string names;
        for (const SourceOptions& other : sources) names += (names.empty() ? "" : ", ") + other.name;
        mount_map.fail_at("index_source",
                          "index_source " + quote(mount.index_source) + " of " + mount_map.path() +
                              " names no source of this profile",
                          "one of the source names: " + names);
      }
      const DeviceKind wanted =
          mount.angle_source == "gpio_index_pulse" ? DeviceKind::kGpioIndexPulse : DeviceKind::kCanopenTrackEncoders;
      if (index->device != wanted) {
        mount_map.fail_at("index_source",
                          "index_source " + quote(mount.index_source) + " is a " + to_string(index->device) +
                              " source, but angle_source is " + mount.angle_source,
                          std::string("a ") + to_string(wanted) + " source");
      }
    }
    // The lidar's axis (sensor z) must make tilt_deg with the spin axis (actuator z), both in the base
    // frame at actuator angle 0.
    const Eigen::Vector3d spin_axis = mount.T_base_actuator.rotation() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d lidar_axis = source.T_base_sensor.rotation() * Eigen::Vector3d::UnitZ();
    const double angle_deg = std::acos(std::clamp(spin_axis.dot(lidar_axis), -1.0, 1.0)) / kDegToRad;
    if (std::abs(angle_deg - mount.tilt_deg) > 0.5) {
      const ConfigMark where = mount_map.has("tilt_deg") ? mount_map.value_mark("tilt_deg") : mount_map.mark();
      throw ConfigError(where,
                        "tilt_deg " + format_number(mount.tilt_deg) + " of " + mount_map.path() +
                            " disagrees with the mount: the sensor's z axis is " +
                            format_number(std::round(angle_deg * 10.0) / 10.0) +
                            " degrees from the actuator's spin axis",
                        "mount.rotation_rpy_deg (sensor at actuator angle 0) and actuated_mount.actuator."
                        "rotation_rpy_deg whose z axes are tilt_deg apart (within 0.5 degrees)");
    }
  }
}

}  // namespace

const SourceOptions* RobotProfile::find_source(const std::string& source_name) const {
  for (const SourceOptions& source : sources) {
    if (source.name == source_name) return &source;
  }
  return nullptr;
}

RobotProfile load_robot_profile(const std::filesystem::path& path) {
  ConfigMap root = ConfigMap::load_file(path);
  RobotProfile profile;
  profile.source_file = path;
  profile.name = path.stem().string();
  profile.description = root.required<std::string>("description");
  profile.base_frame = root.optional<std::string>("base_frame", profile.base_frame);
  if (!is_frame_name(profile.base_frame)) {
    root.fail_at("base_frame", "bad frame name " + quote(profile.base_frame), "letters, digits and '_'");
  }

  std::vector<ConfigMap> source_maps = root.required_map_list("sources");
  std::vector<SourceNodes> nodes;
  nodes.reserve(source_maps.size());
  for (ConfigMap& source_map : source_maps) {
    nodes.push_back(SourceNodes{source_map, {}, std::nullopt});
    profile.sources.push_back(read_source(source_map, nodes.back()));
  }

  if (std::optional<ConfigMap> map = root.optional_map("recording")) {
    RecordingOptions& r = profile.recording;
    r.compression = map->optional_choice("compression", r.compression, {"zstd", "lz4", "none"});
    r.chunk_size_bytes = map->optional<std::uint32_t>("chunk_size_bytes", r.chunk_size_bytes, {4096, 1U << 30});
    r.chunk_max_duration_s = map->optional<double>("chunk_max_duration_s", r.chunk_max_duration_s, {0.0, 60.0, true});
    r.queue_depth = map->optional<std::uint32_t>("queue_depth", r.queue_depth, {1, 1U << 24});
  }
  if (std::optional<ConfigMap> map = root.optional_map("health")) {
    HealthOptions& h = profile.health;
    h.period_s = map->optional<double>("period_s", h.period_s, {0.0, 10.0, true});
    h.liveness_factor = map->optional<double>("liveness_factor", h.liveness_factor, {1.0, 1000.0});
    h.min_silence_s = map->optional<double>("min_silence_s", h.min_silence_s, {0.0, 600.0});
    h.stage_stall_s = map->optional<double>("stage_stall_s", h.stage_stall_s, {0.0, 600.0, true});
  }
  if (std::optional<ConfigMap> map = root.optional_map("realtime")) {
    RealtimeOptions& rt = profile.realtime;
    rt.enabled = map->optional<bool>("enabled", rt.enabled);
    rt.source_priority = map->optional<std::int32_t>("source_priority", rt.source_priority, {1, 99});
    rt.stage_priority = map->optional<std::int32_t>("stage_priority", rt.stage_priority, {1, 99});
  }
  if (std::optional<ConfigMap> map = root.optional_map("mapping")) {
    MappingOptions& m = profile.mapping;
    m.voxel_size_m = map->optional<double>("voxel_size_m", m.voxel_size_m, {0.0, 10.0, true});
    m.max_points = map->optional<std::uint32_t>("max_points", m.max_points, {1, 4000000000U});
    m.slice_resolution_m = map->optional<double>("slice_resolution_m", m.slice_resolution_m, {0.005, 10.0});
    m.slice_obstacle_min_height_m =
        map->optional<double>("slice_obstacle_min_height_m", m.slice_obstacle_min_height_m, {-0.9, 100.0});
    m.slice_obstacle_max_height_m =
        map->optional<double>("slice_obstacle_max_height_m", m.slice_obstacle_max_height_m, {-100.0, 100.0});
    if (m.slice_obstacle_max_height_m < m.slice_obstacle_min_height_m) {
      map->fail_at("slice_obstacle_max_height_m", "is below slice_obstacle_min_height_m",
                   "a height >= slice_obstacle_min_height_m");
    }
  }

  if (std::optional<ConfigMap> map = root.optional_map("odometry")) {
    OdometryOptions& o = profile.odometry;
    o.enabled = map->optional<bool>("enabled", o.enabled);
    o.continuous_time = map->optional<bool>("continuous_time", o.continuous_time);
    o.control_points_per_sweep = map->optional<std::int32_t>("control_points_per_sweep", o.control_points_per_sweep, {1, 16});
    o.odometry_shaped_poses = map->optional<bool>("odometry_shaped_poses", o.odometry_shaped_poses);
    o.odometry_translation_weight =
        map->optional<double>("odometry_translation_weight", o.odometry_translation_weight, {0.0, 1e6});
    o.odometry_rotation_weight = map->optional<double>("odometry_rotation_weight", o.odometry_rotation_weight, {0.0, 1e6});
    o.gravity_weight = map->optional<double>("gravity_weight", o.gravity_weight, {0.0, 1e6});
    o.submap_fine_max_range_m = map->optional<double>("submap_fine_max_range_m", o.submap_fine_max_range_m, {0.0, 1e4});
    o.submap_insertions = map->optional<std::int32_t>("submap_insertions", o.submap_insertions, {2, 100000});
    o.path_period_s = map->optional<double>("path_period_s", o.path_period_s, {0.0, 3600.0});
    o.tsdf_levels = map->optional<std::int32_t>("tsdf_levels", o.tsdf_levels, {1, 4});
    o.registration_voxel_m = map->optional<double>("registration_voxel_m", o.registration_voxel_m, {0.0, 10.0});
    o.max_registration_points =
        map->optional<std::int32_t>("max_registration_points", o.max_registration_points, {100, 1000000});
    o.insertion_voxel_m = map->optional<double>("insertion_voxel_m", o.insertion_voxel_m, {0.0, 10.0});
    o.max_iterations = map->optional<std::int32_t>("max_iterations", o.max_iterations, {1, 1000});
    const std::string update = map->optional<std::string>("tsdf_update", "projective");
    if (update != "projective" && update != "euclidean") {
      map->fail_at("tsdf_update", "unknown TSDF update " + quote(update) + " for " + map->describe("tsdf_update"),
                   "projective or euclidean");
    }
    o.euclidean_update = update == "euclidean";
    const std::string matching = map->optional<std::string>("matching", "tsdf");
    if (matching != "tsdf" && matching != "probability") {
      map->fail_at("matching", "unknown matching map " + quote(matching) + " for " + map->describe("matching"),
                   "tsdf or probability");
    }
    o.probability_matching = matching == "probability";
  }

  if (std::optional<ConfigMap> map = root.optional_map("loop_closure")) {
    LoopClosureOptions& l = profile.loop_closure;
    l.enabled = map->optional<bool>("enabled", l.enabled);
    l.search_threads = map->optional<std::int32_t>("search_threads", l.search_threads, {1, 64});
    l.search_level = map->optional<std::int32_t>("search_level", l.search_level, {0, 7});
    l.max_constraint_distance_m =
        map->optional<double>("max_constraint_distance_m", l.max_constraint_distance_m, {0.0, 1e4, true});
    l.search_window_xy_m = map->optional<double>("search_window_xy_m", l.search_window_xy_m, {0.0, 1e3, true});
    l.search_window_z_m = map->optional<double>("search_window_z_m", l.search_window_z_m, {0.0, 1e3, true});
    l.search_window_yaw_deg = map->optional<double>("search_window_yaw_deg", l.search_window_yaw_deg, {0.0, 180.0});
    l.max_mean_abs_tsdf_m = map->optional<double>("max_mean_abs_tsdf_m", l.max_mean_abs_tsdf_m, {0.0, 10.0, true});
    l.min_overlap_fraction = map->optional<double>("min_overlap_fraction", l.min_overlap_fraction, {0.0, 1.0});
    l.max_verified_rms_m = map->optional<double>("max_verified_rms_m", l.max_verified_rms_m, {0.0, 10.0});
    l.min_verified_fraction = map->optional<double>("min_verified_fraction", l.min_verified_fraction, {0.0, 1.0});
    l.huber_scale = map->optional<double>("huber_scale", l.huber_scale, {0.0, 1e6});
    l.optimize_every_n_sweeps = map->optional<std::int32_t>("optimize_every_n_sweeps", l.optimize_every_n_sweeps, {1, 100000});
    l.live_map_period_s = map->optional<double>("live_map_period_s", l.live_map_period_s, {0.0, 3600.0});
    const auto state_path = [&](std::string_view key) -> std::filesystem::path {
      const std::filesystem::path f(map->optional<std::string>(key, ""));
      if (f.empty()) return f;
      if (!l.enabled) map->fail_at(key, map->describe(key) + " needs loop closure", "enabled: true in loop_closure");
      return f.is_absolute() ? f : path.parent_path() / f;
    };
    l.save_state = state_path("save_state");
    l.load_state = state_path("load_state");
    l.localize = map->optional<bool>("localize", l.localize);
    if (l.localize && l.load_state.empty()) {
      map->fail_at("localize", map->describe("localize") + " is true but there is no map to localise in",
                   "load_state: PATH of a saved 3D SLAM state");
    }
    if (map->has("initial_pose")) {
      l.initial_pose = map->optional_array<double, 4>("initial_pose", std::array<double, 4>{}, {-1e6, 1e6});
    }
    l.global_search_after_rejections =
        map->optional<std::int32_t>("global_search_after_rejections", l.global_search_after_rejections, {0, 100000});
    if (l.enabled && l.search_level >= profile.odometry.tsdf_levels) {
      map->fail_at("search_level", map->describe("search_level") + " is not a level of the odometry's " +
                                       std::to_string(profile.odometry.tsdf_levels) + "-level submaps",
                   "a level below odometry.tsdf_levels");
    }
  }

  if (std::optional<ConfigMap> map = root.optional_map("dds")) {
    DdsOptions& d = profile.dds;
    d.enabled = map->optional<bool>("enabled", d.enabled);
    d.domain_id = map->optional<std::uint32_t>("domain_id", d.domain_id, {0, 232});
    const std::string config_file = map->optional<std::string>("config_file", "");
    if (!config_file.empty()) {
      const std::filesystem::path f(config_file);
      d.config_file = f.is_absolute() ? f : path.parent_path() / f;
      if (!std::filesystem::is_regular_file(d.config_file)) {
        map->fail_at("config_file", "no such file " + quote(d.config_file.string()), "a Cyclone DDS XML file");
      }
    }
    d.enclave = map->optional<std::string>("enclave", d.enclave);
    d.points_max_rate_hz = map->optional<double>("points_max_rate_hz", d.points_max_rate_hz, {0.0, 1000.0});
    d.map_points_period_s = map->optional<double>("map_points_period_s", d.map_points_period_s, {0.0, 3600.0});
    d.status_period_s = map->optional<double>("status_period_s", d.status_period_s, {0.0, 3600.0});
    d.tf_static = map->optional<bool>("tf_static", d.tf_static);
    d.commands = map->optional<bool>("commands", d.commands);
    d.velocity_commands = map->optional<bool>("velocity_commands", d.velocity_commands);
    d.cameras = map->optional<bool>("cameras", d.cameras);
    d.camera_max_rate_hz = map->optional<double>("camera_max_rate_hz", d.camera_max_rate_hz, {0.0, 1000.0});
    d.occupancy_grid = map->optional<bool>("occupancy_grid", d.occupancy_grid);
    d.shared_memory = map->optional<bool>("shared_memory", d.shared_memory);
    d.roudi_command = map->optional<std::string>("roudi_command", d.roudi_command);
    if (d.roudi_command.find_first_not_of(" \t") == std::string::npos) {
      map->fail_at("roudi_command", "roudi_command is an empty command", "a program name or path, then its arguments");
    }
    d.roudi_start_timeout_s =
        map->optional<double>("roudi_start_timeout_s", d.roudi_start_timeout_s, {0.1, 120.0});
    d.handover_spin_us = map->optional<double>("handover_spin_us", d.handover_spin_us, {0.0, 2000.0});
  }

  if (std::optional<ConfigMap> map = root.optional_map("drive")) {
    DriveOptions& d = profile.drive;
    d.enabled = map->optional<bool>("enabled", true);
    d.source = map->required<std::string>("source");
    const SourceOptions* tracks = profile.find_source(d.source);
    if (tracks == nullptr || tracks->device != DeviceKind::kCanopenTrackEncoders) {
      map->fail_at("source", "drive source " + quote(d.source) + " is not a canopen_track_encoders source of this profile",
                   "the name of the source whose CAN bus carries the track drives");
    }
    if (std::optional<ConfigMap> command = map->optional_map("command")) {
      d.command = drivers::read_track_command_encoding(*command);
    } else {
      const auto rpdo = map->optional<std::uint32_t>("rpdo", 1, {1, 4});
      try {
        d.command = drivers::canopen_rpdo_command_for(track_encoder_config_of(*tracks), rpdo);
      } catch (const std::invalid_argument& e) {
        map->fail_at("source", std::string("no default drive command: ") + e.what(),
                     "drive.command: {preset: custom, left: {...}, right: {...}}");
      }
    }
    drivers::MotorCommandOptions& l = d.limits;
    l.kinematics.track_width_m = map->required<double>("track_width_m", {0.05, 10.0});
    l.kinematics.slip_factor = map->optional<double>("slip_factor", l.kinematics.slip_factor, {1.0, 10.0});
    l.max_track_speed_m_s = map->optional<double>("max_track_speed_m_s", l.max_track_speed_m_s, {0.01, 10.0});
    l.max_track_acceleration_m_s2 =
        map->optional<double>("max_track_acceleration_m_s2", l.max_track_acceleration_m_s2, {0.01, 100.0});
    l.deadman_timeout = Duration::seconds(
        map->optional<double>("deadman_timeout_s", l.deadman_timeout.to_seconds(), {0.02, 5.0}));
    d.period_s = map->optional<double>("period_s", d.period_s, {0.002, 0.5});
    if (d.period_s * 2.0 > l.deadman_timeout.to_seconds()) {
      map->fail_at("period_s", "the control period must be at most half the dead-man timeout",
                   "period_s <= deadman_timeout_s / 2");
    }
  }

  root.finish();
  check_cross_fields(profile, nodes);
  for (SourceOptions& source : profile.sources) {
    if (source.ouster && source.ouster->metadata_path.is_relative()) {
      source.ouster->metadata_path = path.parent_path() / source.ouster->metadata_path;
    }
  }
  return profile;
}

std::optional<OdometrySources> odometry_sources(const RobotProfile& profile) {
  if (!profile.odometry.enabled) return std::nullopt;
  OdometrySources o;
  for (const SourceOptions& s : profile.sources) {
    const bool lidar = is_velodyne(s.device) || (s.device == DeviceKind::kOuster && s.ouster.has_value());
    if (lidar && o.lidar == nullptr) o.lidar = &s;
    if (s.device == DeviceKind::kXsensMti && o.imu == nullptr) o.imu = &s;
    if (s.device == DeviceKind::kCanopenTrackEncoders && o.tracks == nullptr) o.tracks = &s;
  }
  if (o.lidar == nullptr || o.imu == nullptr || o.tracks == nullptr) return std::nullopt;
  return o;
}

drivers::TrackEncoderConfig track_encoder_config_of(const SourceOptions& source) {
  if (source.track_encoders) return *source.track_encoders;
  return drivers::make_canopen_tpdo_config(drivers::CanopenTpdoPreset{});
}

const char* to_string(DeviceKind kind) {
  switch (kind) {
    case DeviceKind::kVelodyneVlp16: return "velodyne_vlp16";
    case DeviceKind::kVelodyneVlp32c: return "velodyne_vlp32c";
    case DeviceKind::kVelodyneHdl32e: return "velodyne_hdl32e";
    case DeviceKind::kOuster: return "ouster";
    case DeviceKind::kXsensMti: return "xsens_mti";
    case DeviceKind::kCanopenTrackEncoders: return "canopen_track_encoders";
    case DeviceKind::kTiMmwaveRadar: return "ti_mmwave_radar";
    case DeviceKind::kV4l2Camera: return "v4l2_camera";
    case DeviceKind::kGpioIndexPulse: return "gpio_index_pulse";
    case DeviceKind::kCarmenLaserLog: return "carmen_laser_log";
    case DeviceKind::kSafecastBgeigie: return "safecast_bgeigie";
  }
  return "unknown";
}

const char* to_string(TransportKind kind) {
  switch (kind) {
    case TransportKind::kUdp: return "udp";
    case TransportKind::kSerial: return "serial";
    case TransportKind::kCan: return "can";
    case TransportKind::kV4l2: return "v4l2";
    case TransportKind::kGpio: return "gpio";
    case TransportKind::kReplayOnly: return "replay_only";
  }
  return "unknown";
}

const char* to_string(OverflowPolicy policy) {
  switch (policy) {
    case OverflowPolicy::kNeverDrop: return "never_drop";
    case OverflowPolicy::kDropOldest: return "drop_oldest";
  }
  return "unknown";
}

}  // namespace cairn::daemon
