#include "cairn/drivers/ouster/ouster_capture.h"

#include "cairn/drivers/pcap/pcap_reader.h"

namespace cairn::drivers {

Result<OusterCapture> read_ouster_capture(const std::string& pcap_path, std::uint16_t lidar_port, std::uint16_t imu_port) {
  auto reader = PcapReader::open(pcap_path);
  if (!reader) return reader.error();
  OusterCapture out;
  const auto done = (*reader)->for_each([&](const UdpDatagram& d) {
    if (d.dst_port == lidar_port) {
      out.lidar_packets.emplace_back(d.payload.begin(), d.payload.end());
      out.lidar_capture_times.push_back(d.capture_time);
    } else if (d.dst_port == imu_port) {
      out.imu_packets.emplace_back(d.payload.begin(), d.payload.end());
      out.imu_capture_times.push_back(d.capture_time);
    } else {
      ++out.other_datagrams;
    }
  });
  if (!done) return done.error();
  return out;
}

}  // namespace cairn::drivers
