#pragma once
// Loads the Ouster datagrams of a pcap capture into memory, split by destination port (lidar / IMU
// ports from the metadata). For tests, benchmarks and `cairn decode`; live use goes through
// UdpReceiver and the batcher directly.

#include <cstdint>
#include <string>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/time.h"

namespace cairn::drivers {

struct OusterCapture {
  std::vector<std::vector<std::byte>> lidar_packets;  // capture order
  std::vector<Time> lidar_capture_times;
  std::vector<std::vector<std::byte>> imu_packets;
  std::vector<Time> imu_capture_times;
  std::uint64_t other_datagrams = 0;  // on neither port
};

// Error when the file cannot be read as pcap/pcapng or is damaged.
Result<OusterCapture> read_ouster_capture(const std::string& pcap_path, std::uint16_t lidar_port, std::uint16_t imu_port);

}  // namespace cairn::drivers
