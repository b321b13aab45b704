#include "cairn/daemon/profile.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cairn/core/config_error.h"

namespace cairn::daemon {
namespace {

const std::filesystem::path kProfileDir = std::filesystem::path(CAIRN_SOURCE_DIR) / "config" / "profiles";

RobotProfile load_named(const std::string& name) { return load_robot_profile(kProfileDir / (name + ".yaml")); }

const UdpStreamOptions* find_stream(const SourceOptions& source, const std::string& name) {
  for (const UdpStreamOptions& stream : source.udp.streams) {
    if (stream.name == name) return &stream;
  }
  return nullptr;
}

std::filesystem::path write_profile(const std::string& stem, const std::string& text) {
  // One folder per test: ctest runs the discovered tests as parallel processes.
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "cairn_profile_test" /
                                    testing::UnitTest::GetInstance()->current_test_info()->name();
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / (stem + ".yaml");
  std::ofstream(path) << text;
  return path;
}

ConfigError load_error(const std::string& text, std::filesystem::path* path_out = nullptr) {
  const std::filesystem::path path = write_profile("bad", text);
  if (path_out != nullptr) *path_out = path;
  try {
    load_robot_profile(path);
  } catch (const ConfigError& error) {
    return error;
  }
  ADD_FAILURE() << "no ConfigError for:\n" << text;
  return ConfigError(ConfigMark{"", 0, 0}, "");
}

#define EXPECT_PROFILE_ERROR(text, line_, column_, message_part, expected_part)        \
  do {                                                                                 \
    std::filesystem::path path;                                                        \
    const ConfigError error = load_error(text, &path);                                 \
    EXPECT_EQ(error.file(), path.string());                                            \
    EXPECT_EQ(error.line(), line_) << error.what();                                    \
    EXPECT_EQ(error.column(), column_) << error.what();                                \
    EXPECT_NE(error.message().find(message_part), std::string::npos) << error.what();  \
    EXPECT_NE(error.expected().find(expected_part), std::string::npos) << error.what(); \
  } while (false)

// A valid two-source profile; the cases below break one thing each.
constexpr const char* kHeader =
    "description: test\n"
    "sources:\n"
    "  - name: lidar\n"
    "    device: velodyne_vlp16\n"
    "    udp:\n"
    "      streams:\n"
    "        - {name: data, port: 2368}\n"
    "    expected_rate_hz: 754\n";  // 8 lines

TEST(RobotProfile, EveryProfileInConfigFolderLoads) {
  std::vector<std::filesystem::path> paths;
  for (const auto& entry : std::filesystem::directory_iterator(kProfileDir)) {
    if (entry.path().extension() == ".yaml") paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  ASSERT_GE(paths.size(), 5U);
  for (const std::filesystem::path& path : paths) {
    SCOPED_TRACE(path.string());
    RobotProfile profile;
    try {
      profile = load_robot_profile(path);
    } catch (const ConfigError& error) {
      ADD_FAILURE() << error.what();
      continue;
    }
    EXPECT_EQ(profile.name, path.stem().string());
    EXPECT_EQ(profile.source_file, path);
    EXPECT_FALSE(profile.description.empty());
    EXPECT_FALSE(profile.sources.empty());
    for (const SourceOptions& source : profile.sources) {
      EXPECT_EQ(profile.find_source(source.name), &source);
      if (source.critical) {
        EXPECT_GT(source.expected_rate_hz, 0.0) << source.name;
      }
    }
  }
}

TEST(RobotProfile, VelodyneProfilesBindAllAddressesOnPort2368) {
  for (const std::string name : {"vlp16-tilted-spinning", "vlp16-static", "sim"}) {
    SCOPED_TRACE(name);
    const RobotProfile profile = load_named(name);
    const SourceOptions* lidar = profile.find_source("vlp16");
    ASSERT_NE(lidar, nullptr);
    EXPECT_EQ(lidar->device, DeviceKind::kVelodyneVlp16);
    EXPECT_EQ(lidar->transport, TransportKind::kUdp);
    EXPECT_EQ(lidar->udp.bind_address, "0.0.0.0");
    const UdpStreamOptions* data = find_stream(*lidar, "data");
    const UdpStreamOptions* position = find_stream(*lidar, "position");
    ASSERT_NE(data, nullptr);
    ASSERT_NE(position, nullptr);
    EXPECT_EQ(data->port, 2368);
    EXPECT_EQ(position->port, 8308);
    EXPECT_DOUBLE_EQ(lidar->expected_rate_hz, 754.0);
    EXPECT_EQ(lidar->queue.overflow, OverflowPolicy::kDropOldest);
    ASSERT_TRUE(lidar->lidar.has_value());
  }
}

TEST(RobotProfile, TiltedSpinningProfileDescribesTheWholeRobot) {
  const RobotProfile profile = load_named("vlp16-tilted-spinning");
  const SourceOptions* lidar = profile.find_source("vlp16");
  ASSERT_NE(lidar, nullptr);
  ASSERT_TRUE(lidar->actuated_mount.has_value());
  EXPECT_DOUBLE_EQ(lidar->actuated_mount->tilt_deg, 45.0);
  EXPECT_DOUBLE_EQ(lidar->actuated_mount->sweep_turns, 0.5);
  EXPECT_EQ(lidar->actuated_mount->angle_source, "gpio_index_pulse");
  const SourceOptions* index = profile.find_source(lidar->actuated_mount->index_source);
  ASSERT_NE(index, nullptr);
  EXPECT_EQ(index->device, DeviceKind::kGpioIndexPulse);
  EXPECT_EQ(index->transport, TransportKind::kGpio);
  EXPECT_EQ(index->queue.overflow, OverflowPolicy::kNeverDrop);
  // The lidar axis is 45 degrees from the (vertical) spin axis at actuator angle 0.
  const Eigen::Vector3d lidar_axis = lidar->T_base_sensor.rotation() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::acos(lidar_axis.z()) * 180.0 / M_PI, 45.0, 1e-9);

  const SourceOptions* imu = profile.find_source("imu");
  ASSERT_NE(imu, nullptr);
  EXPECT_EQ(imu->device, DeviceKind::kXsensMti);
  EXPECT_EQ(imu->transport, TransportKind::kSerial);
  EXPECT_EQ(imu->serial.device_path, "/dev/ttyUSB0");
  EXPECT_EQ(imu->serial.baud_rate, 921600U);
  EXPECT_EQ(imu->queue.overflow, OverflowPolicy::kNeverDrop);

  const SourceOptions* tracks = profile.find_source("tracks");
  ASSERT_NE(tracks, nullptr);
  EXPECT_EQ(tracks->transport, TransportKind::kCan);
  EXPECT_EQ(tracks->can.interface_name, "can0");
  EXPECT_EQ(tracks->queue.overflow, OverflowPolicy::kNeverDrop);

  const SourceOptions* radar = profile.find_source("radar");
  ASSERT_NE(radar, nullptr);
  EXPECT_EQ(radar->device, DeviceKind::kTiMmwaveRadar);
  EXPECT_EQ(radar->transport, TransportKind::kSerial);
  EXPECT_FALSE(radar->critical);

  const SourceOptions* camera = profile.find_source("camera");
  ASSERT_NE(camera, nullptr);
  EXPECT_EQ(camera->transport, TransportKind::kV4l2);
  EXPECT_EQ(camera->v4l2.device_path, "/dev/video0");
  EXPECT_FALSE(camera->lidar.has_value());
  EXPECT_EQ(profile.find_source("nonexistent"), nullptr);
}

TEST(RobotProfile, OusterProfileUsesPorts7502And7503WithNeverDroppingImu) {
  const RobotProfile profile = load_named("ouster-os0-128");
  const SourceOptions* lidar = profile.find_source("os0");
  const SourceOptions* imu = profile.find_source("os0_imu");
  ASSERT_NE(lidar, nullptr);
  ASSERT_NE(imu, nullptr);
  const UdpStreamOptions* data = find_stream(*lidar, "data");
  const UdpStreamOptions* imu_stream = find_stream(*imu, "imu");
  ASSERT_NE(data, nullptr);
  ASSERT_NE(imu_stream, nullptr);
  EXPECT_EQ(data->port, 7502);
  EXPECT_EQ(imu_stream->port, 7503);
  EXPECT_DOUBLE_EQ(lidar->expected_rate_hz, 1024.0 * 10.0 / 16.0);
  EXPECT_EQ(lidar->queue.overflow, OverflowPolicy::kDropOldest);
  EXPECT_EQ(imu->queue.overflow, OverflowPolicy::kNeverDrop);
  EXPECT_TRUE(lidar->lidar.has_value());
  EXPECT_FALSE(imu->lidar.has_value());
}

TEST(RobotProfile, LaserProfileIsReplayOnlyWithRangeLimits) {
  const RobotProfile profile = load_named("laser-2d");
  ASSERT_EQ(profile.sources.size(), 1U);
  const SourceOptions& laser = profile.sources.front();
  EXPECT_EQ(laser.device, DeviceKind::kCarmenLaserLog);
  EXPECT_EQ(laser.transport, TransportKind::kReplayOnly);
  ASSERT_TRUE(laser.lidar.has_value());
  EXPECT_DOUBLE_EQ(laser.lidar->min_range_m, 0.1);
  EXPECT_DOUBLE_EQ(laser.lidar->max_range_m, 80.0);
  EXPECT_FALSE(profile.realtime.enabled);
}

TEST(RobotProfile, SimProfileUsesPtyAndVirtualCan) {
  const RobotProfile profile = load_named("sim");
  const SourceOptions* imu = profile.find_source("imu");
  const SourceOptions* tracks = profile.find_source("tracks");
  ASSERT_NE(imu, nullptr);
  ASSERT_NE(tracks, nullptr);
  EXPECT_EQ(imu->serial.device_path, "/tmp/cairn-sim/imu");
  EXPECT_EQ(tracks->can.interface_name, "vcan0");
  EXPECT_FALSE(profile.realtime.enabled);
}

TEST(RobotProfile, AppliesHeaderDefaultsWhenBlocksAreOmitted) {
  const std::filesystem::path path = write_profile("minimal", std::string(kHeader) +
                                                                  "  - name: imu\n"
                                                                  "    device: xsens_mti\n"
                                                                  "    serial: {device_path: /dev/ttyUSB1}\n"
                                                                  "    expected_rate_hz: 100\n");
  const RobotProfile profile = load_robot_profile(path);
  EXPECT_EQ(profile.name, "minimal");
  EXPECT_EQ(profile.base_frame, "base_link");
  const RobotProfile defaults;
  EXPECT_EQ(profile.recording.compression, defaults.recording.compression);
  EXPECT_DOUBLE_EQ(profile.health.period_s, defaults.health.period_s);
  EXPECT_EQ(profile.realtime.source_priority, defaults.realtime.source_priority);
  EXPECT_DOUBLE_EQ(profile.mapping.voxel_size_m, defaults.mapping.voxel_size_m);
  const SourceOptions& lidar = profile.sources[0];
  EXPECT_EQ(lidar.udp.bind_address, "0.0.0.0");
  EXPECT_EQ(lidar.udp.receive_buffer_bytes, UdpTransportOptions{}.receive_buffer_bytes);
  EXPECT_EQ(lidar.queue.depth, QueueOptions{}.depth);
  EXPECT_EQ(lidar.queue.overflow, OverflowPolicy::kDropOldest);
  EXPECT_TRUE(lidar.critical);
  ASSERT_TRUE(lidar.lidar.has_value());
  EXPECT_DOUBLE_EQ(lidar.lidar->max_range_m, LidarOptions{}.max_range_m);
  EXPECT_FALSE(lidar.actuated_mount.has_value());
  const SourceOptions& imu = profile.sources[1];
  EXPECT_EQ(imu.serial.baud_rate, 921600U);
  EXPECT_EQ(imu.queue.overflow, OverflowPolicy::kNeverDrop);
}

TEST(RobotProfile, RejectsDuplicateUdpPortAcrossSources) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "  - name: other\n"
                           "    device: ouster\n"
                           "    udp:\n"
                           "      streams:\n"
                           "        - {name: data, port: 2368}\n"
                           "    expected_rate_hz: 640\n",
                       13, 30,
                       "UDP port 2368 of sources[1].udp.streams[0] is already used by sources[0].udp.streams[0] "
                       "(source 'lidar', stream 'data')",
                       "a distinct port");
}

TEST(RobotProfile, RejectsDuplicateUdpPortWithinSource) {
  EXPECT_PROFILE_ERROR(
      "description: test\n"
      "sources:\n"
      "  - name: lidar\n"
      "    device: velodyne_vlp16\n"
      "    udp:\n"
      "      streams:\n"
      "        - {name: data, port: 2368}\n"
      "        - {name: position, port: 2368}\n"
      "    expected_rate_hz: 754\n",
      8, 34, "UDP port 2368 of sources[0].udp.streams[1] is already used by sources[0].udp.streams[0]",
      "a distinct port");
}

TEST(RobotProfile, RejectsImuWithDropOldestExplainingWhy) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "  - name: imu\n"
                           "    device: xsens_mti\n"
                           "    serial: {device_path: /dev/ttyUSB0}\n"
                           "    expected_rate_hz: 400\n"
                           "    queue: {depth: 4096, overflow: drop_oldest}\n",
                       13, 36,
                       "source 'imu' carries IMU samples: drop_oldest would silently discard samples the estimator "
                       "integrates",
                       "overflow: never_drop");
}

TEST(RobotProfile, RejectsEncoderWithDropOldest) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "  - name: tracks\n"
                           "    device: canopen_track_encoders\n"
                           "    can: {interface: can0}\n"
                           "    expected_rate_hz: 200\n"
                           "    queue:\n"
                           "      overflow: drop_oldest\n",
                       14, 17, "carries track encoder counts", "overflow: never_drop");
}

TEST(RobotProfile, RejectsTransportThatDoesNotFitDevice) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "  - name: imu\n"
                           "    device: xsens_mti\n"
                           "    udp: {streams: [{name: imu, port: 9000}]}\n"
                           "    expected_rate_hz: 400\n",
                       11, 5, "device xsens_mti cannot use transport 'udp' (source 'imu')", "serial for xsens_mti");
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "  - name: log\n"
                           "    device: carmen_laser_log\n"
                           "    serial: {device_path: /dev/ttyS0}\n"
                           "    critical: false\n",
                       11, 5, "device carmen_laser_log cannot use transport 'serial'",
                       "replay_only: true for carmen_laser_log");
}

TEST(RobotProfile, RejectsTwoTransportsAtTheSecond) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "  - name: imu\n"
                           "    device: xsens_mti\n"
                           "    serial: {device_path: /dev/ttyUSB0}\n"
                           "    can: {interface: can0}\n"
                           "    expected_rate_hz: 400\n",
                       12, 5, "has two transports, 'serial' and 'can'", "exactly one of: udp, serial");
}

TEST(RobotProfile, RejectsSourceWithoutTransportAtTheSource) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "  - name: imu\n"
                           "    device: xsens_mti\n"
                           "    expected_rate_hz: 400\n",
                       9, 5, "source 'imu' (sources[1]) has no transport", "replay_only: true");
}

TEST(RobotProfile, RejectsDanglingIndexSource) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "    mount: {rotation_rpy_deg: [0, 45, 0]}\n"
                           "    actuated_mount:\n"
                           "      tilt_deg: 45\n"
                           "      index_source: spinner\n",
                       12, 21, "index_source 'spinner' of sources[0].actuated_mount names no source",
                       "one of the source names: lidar");
}

TEST(RobotProfile, RejectsIndexSourceOfWrongDevice) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "    mount: {rotation_rpy_deg: [0, 45, 0]}\n"
                           "    actuated_mount: {index_source: lidar}\n",
                       10, 36, "index_source 'lidar' is a velodyne_vlp16 source, but angle_source is gpio_index_pulse",
                       "a gpio_index_pulse source");
}

TEST(RobotProfile, RejectsSweepTurnsOtherThanHalfOrOne) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "    actuated_mount:\n"
                           "      angle_source: constant_speed\n"
                           "      sweep_turns: 2\n",
                       11, 20, "bad value 2 for 'sweep_turns' in sources[0].actuated_mount", "0.5");
}

TEST(RobotProfile, RejectsTiltThatDisagreesWithMountRotation) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "    actuated_mount:\n"
                           "      tilt_deg: 45\n"
                           "      angle_source: constant_speed\n",
                       10, 17, "the sensor's z axis is 0 degrees from the actuator's spin axis", "tilt_deg apart");
}

TEST(RobotProfile, RejectsDuplicateSourceName) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "  - name: lidar\n"
                           "    device: xsens_mti\n"
                           "    serial: {device_path: /dev/ttyUSB0}\n"
                           "    expected_rate_hz: 400\n",
                       9, 11, "duplicate source name 'lidar' (also sources[0], line 3)", "a unique name");
}

TEST(RobotProfile, RejectsSourceNameOutsideLowerCaseIdentifiers) {
  EXPECT_PROFILE_ERROR(
      "description: test\n"
      "sources:\n"
      "  - name: Front-Lidar\n",
      3, 11, "bad source name 'Front-Lidar' in sources[0]", "[a-z0-9_]+");
}

TEST(RobotProfile, RejectsCriticalSourceWithoutRate) {
  EXPECT_PROFILE_ERROR(
      "description: test\n"
      "sources:\n"
      "  - name: lidar\n"
      "    device: velodyne_vlp16\n"
      "    udp: {streams: [{name: data, port: 2368}]}\n",
      3, 5, "critical source 'lidar' has no expected_rate_hz", "critical: false");
}

TEST(RobotProfile, RejectsLidarOptionsOnNonLidar) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "  - name: imu\n"
                           "    device: xsens_mti\n"
                           "    serial: {device_path: /dev/ttyUSB0}\n"
                           "    expected_rate_hz: 400\n"
                           "    lidar: {max_range_m: 10}\n",
                       13, 5, "lidar options on source 'imu', which is not a lidar", "lidar only on");
}

TEST(RobotProfile, RejectsNonStandardBaudRate) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) +
                           "  - name: imu\n"
                           "    device: xsens_mti\n"
                           "    serial: {device_path: /dev/ttyUSB0, baud_rate: 3686400}\n"
                           "    expected_rate_hz: 400\n",
                       11, 52, "baud rate 3686400", "921600");
}

TEST(RobotProfile, RejectsUnknownStreamNameForDevice) {
  EXPECT_PROFILE_ERROR(
      "description: test\n"
      "sources:\n"
      "  - name: lidar\n"
      "    device: velodyne_vlp16\n"
      "    udp: {streams: [{name: lidar, port: 2368}]}\n",
      5, 28, "bad stream name 'lidar' for a velodyne_vlp16 source", "one of: data, position");
}

TEST(RobotProfile, RejectsUnknownSourceKeyWithUnitHint) {
  EXPECT_PROFILE_ERROR(
      "description: test\n"
      "sources:\n"
      "  - name: lidar\n"
      "    device: velodyne_vlp16\n"
      "    udp: {streams: [{name: data, port: 2368}]}\n"
      "    expected_rate_hz: 754\n"
      "    lidar: {max_range: 80}\n",
      7, 13, "unknown key 'max_range' in sources[0].lidar: this key is in metres, write 'max_range_m'",
      "one of: min_range_m, max_range_m");
}

TEST(RobotProfile, RejectsMinRangeNotBelowMaxRange) {
  EXPECT_PROFILE_ERROR(std::string(kHeader) + "    lidar: {min_range_m: 5, max_range_m: 2}\n", 9, 42,
                       "max_range_m 2 is not above min_range_m 5", "min_range_m < max_range_m");
}

TEST(RobotProfile, RejectsMissingDescriptionAtTopLevel) {
  EXPECT_PROFILE_ERROR(
      "sources:\n"
      "  - name: lidar\n",
      1, 1, "missing required key 'description'", "a string");
}

}  // namespace
}  // namespace cairn::daemon
