#pragma once
// What the live-bench tests share: the simulator's robot (config/profiles/sim.yaml) as a profile with
// loopback UDP on free ports and the ptys (Xsens, radar, the tracks' candump stream) in a test folder.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace cairn::testing {

namespace fs = std::filesystem;

// The simulated CANopen bus (track_encoder_simulator.h): SYNC every 10 ms, then a TPDO1 of each of the
// two nodes; a heartbeat of each node every 100 ms.
constexpr double kTrackFramesHz = 100.0 * 3 + 10.0 * 2;

// A UDP port on 127.0.0.1 nobody is bound to right now.
inline std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(a);
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  EXPECT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len), 0);
  ::close(fd);
  return ntohs(a.sin_port);
}

// The simulator's robot (config/profiles/sim.yaml) with loopback UDP on free ports and the ptys in `dir`.
// `extra`: more top-level sections (dds:, drive:).
inline std::string live_profile(const fs::path& dir, std::uint16_t data_port, std::uint16_t position_port,
                                const std::string& extra = "") {
  std::ostringstream p;
  p << "description: \"cairn-sim --live bench (integration test)\"\n"
       "sources:\n"
       "  - name: vlp16\n"
       "    device: velodyne_vlp16\n"
       "    udp:\n"
       "      bind_address: 127.0.0.1\n"
       "      streams:\n"
    << "        - {name: data, port: " << data_port << "}\n"
    << "        - {name: position, port: " << position_port << "}\n"
    << "    expected_rate_hz: 754\n"
       "    queue: {depth: 4096}\n"
       "    mount: {translation_m: [0.10, 0.0, 0.60], rotation_rpy_deg: [0.0, 45.0, 0.0]}\n"
       "    actuated_mount:\n"
       "      tilt_deg: 45\n"
       "      nominal_rate_hz: 0.5\n"
       "      angle_source: constant_speed\n"
       "      sweep_turns: 0.5\n"
       "      actuator: {translation_m: [0.10, 0.0, 0.50]}\n"
       "  - name: imu\n"
       "    device: xsens_mti\n"
    << "    serial: {device_path: " << (dir / "dev/imu").string() << ", baud_rate: 921600}\n"
    << "    xsens: {imu_rate_hz: 400}\n"
       "    expected_rate_hz: 400\n"
       "    queue: {depth: 4096}\n"
       "  - name: tracks\n"
       "    device: canopen_track_encoders\n"
    << "    can: {candump_stream: " << (dir / "dev/tracks").string() << "}\n"
    << "    expected_rate_hz: " << kTrackFramesHz << "\n"
       "    queue: {depth: 4096}\n"
       "  - name: radar\n"
       "    device: ti_mmwave_radar\n"
    << "    serial: {device_path: " << (dir / "dev/radar").string() << ", baud_rate: 921600}\n"
    << "    expected_rate_hz: 10\n"
       "    critical: false\n"
       "    mount: {translation_m: [0.35, 0.0, 0.30]}\n"
       "realtime: {enabled: false}\n"
    << extra;
  return p.str();
}

inline bool wait_for_path(const fs::path& p, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    std::error_code ec;
    if (fs::exists(p, ec)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace cairn::testing
