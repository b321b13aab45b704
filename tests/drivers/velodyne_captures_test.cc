// Real Velodyne captures (VeloView, rust-lidar-utils, btlad) decode without error through
// PcapReader → VelodynePacketDecoder → SweepAssembler, with the firing slots per rotation the
// measured rotation rate predicts; the product/return bytes are reported as received (0x21 on early
// VLP-16 firmware) while the calibration comes from the configured model. Also measures decode
// throughput.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <vector>

#include "cairn/drivers/pcap/pcap_reader.h"
#include "cairn/drivers/velodyne/sweep_assembler.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "cairn/drivers/velodyne/velodyne_position_packet.h"
#include "cairn/drivers/velodyne/velodyne_time_reconstructor.h"

namespace cairn::drivers {
namespace {

struct Capture {
  const char* file;
  VelodyneModel model;
  std::uint8_t product_id;
  double packets_per_second;
};

struct Packet {
  Time capture_time;
  std::vector<std::byte> bytes;
};

std::vector<Packet> data_packets(const std::string& path, std::size_t& position_packets) {
  std::vector<Packet> out;
  position_packets = 0;
  auto reader = PcapReader::open(path);
  EXPECT_TRUE(reader.ok());
  if (!reader) return out;
  EXPECT_TRUE((*reader)->for_each([&](const UdpDatagram& d) {
    if (d.dst_port == 2368) out.push_back({d.capture_time, {d.payload.begin(), d.payload.end()}});
    if (d.dst_port == 8308) {
      EXPECT_TRUE(decode_velodyne_position_packet(d.payload).ok());
      ++position_packets;
    }
  }).ok());
  return out;
}

TEST(VelodyneCaptures, DecodeWithoutErrorAndGivePlausiblePointsPerRotation) {
  const Capture captures[] = {
      {"velodyne-veloview-testdata/vlp-16-test-90deg-1-50-frames.pcap", VelodyneModel::kVlp16, 0x21, 754},
      {"lidar-pcaps-rust-lidar-utils/velodyne_vlp16.pcap", VelodyneModel::kVlp16, 0x21, 754},
      {"lidar-pcaps-rust-lidar-utils/velodyne_example.pcap", VelodyneModel::kVlp16, 0x22, 754},
      {"velodyne-btlad-scanparser/my.pcap", VelodyneModel::kVlp16, 0x22, 754},
      {"velodyne-veloview-testdata/monterey-first-100-packets.pcap", VelodyneModel::kHdl32e, 0x21, 1808},
      {"lidar-pcaps-rust-lidar-utils/hdl32_example.pcap", VelodyneModel::kHdl32e, 0x21, 1808},
      {"lidar-pcaps-rust-lidar-utils/velodyne_vlp32.pcap", VelodyneModel::kHdl32e, 0x21, 1808},
  };
  for (const Capture& c : captures) {
    const std::string path = std::string(CAIRN_SHARED_DATA_DIR) + "/" + c.file;
    if (!std::ifstream(path).good()) GTEST_SKIP() << "missing " << path;
    std::size_t positions = 0;
    const std::vector<Packet> packets = data_packets(path, positions);
    ASSERT_FALSE(packets.empty()) << c.file;
    const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(c.model));
    SweepAssembler assembler;
    VelodyneTimeReconstructor clock(VelodyneTimeReconstructor::Mode::kMonotonicUnwrap);  // no GPS in most
    std::vector<VelodynePoint> pts;
    std::size_t slots = 0;
    std::vector<std::size_t> slots_at_cut;
    std::vector<std::size_t> points_per_sweep;
    double azimuth_advance_deg = 0;
    float previous_first = -1;
    std::size_t emitted = 0;
    for (const Packet& p : packets) {
      pts.clear();
      auto info = decoder.decode(p.bytes, VelodyneReturnSelection::kAll, pts);
      ASSERT_TRUE(info.ok()) << c.file << ": " << info.error().message;
      EXPECT_EQ(info->product_id, c.product_id) << c.file;
      EXPECT_EQ(info->return_mode, 0x37) << c.file;
      emitted += info->points_emitted;
      if (previous_first >= 0) azimuth_advance_deg += std::fmod(info->first_azimuth_deg - previous_first + 360.0F, 360.0F);
      previous_first = info->first_azimuth_deg;
      const Time t = clock.reconstruct(info->timestamp_us_past_hour, p.capture_time);
      // Sensor clock and capture clock advance together (anchored at the first packet); my.pcap
      // was captured with ~0.15 s of host-side buffering jitter.
      EXPECT_LT(std::abs((t - p.capture_time).to_seconds()), 0.25) << c.file;
      assembler.add_packet(t, pts, [&](const PointCloud& cloud, const SweepStats& stats) {
        slots_at_cut.push_back(slots);
        points_per_sweep.push_back(cloud.size());
        EXPECT_EQ(stats.points, cloud.size());
        EXPECT_EQ(cloud.time_offsets_ns().front(), 0);
        EXPECT_LT(cloud.time_offsets_ns().back(), 250'000'000);
      });
      slots += 384;
    }
    const double degrees_per_packet = azimuth_advance_deg / static_cast<double>(packets.size() - 1);
    const double expected_slots = 384.0 * 360.0 / degrees_per_packet;
    const double rpm = degrees_per_packet * c.packets_per_second / 6.0;
    std::size_t complete = 0;
    for (std::size_t i = 1; i < slots_at_cut.size(); ++i) {
      const double per_rotation = static_cast<double>(slots_at_cut[i] - slots_at_cut[i - 1]);
      EXPECT_NEAR(per_rotation, expected_slots, 0.03 * expected_slots + 384) << c.file << " sweep " << i;
      ++complete;
    }
    std::printf("%s: %zu data + %zu position packets, %.0f rpm, %zu complete rotations, %.0f slots/rotation "
                "expected, %zu points emitted (%.1f %% non-zero)\n",
                c.file, packets.size(), positions, rpm, complete, expected_slots, emitted,
                100.0 * static_cast<double>(emitted) / static_cast<double>(slots));
  }
}

TEST(VelodyneCaptures, MeasuresDecodeThroughput) {
  const std::string path = std::string(CAIRN_SHARED_DATA_DIR) + "/velodyne-veloview-testdata/vlp-16-test-90deg-1-50-frames.pcap";
  if (!std::ifstream(path).good()) GTEST_SKIP() << "missing " << path;
  std::size_t positions = 0;
  const std::vector<Packet> packets = data_packets(path, positions);
  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  std::vector<VelodynePoint> pts;
  pts.reserve(VelodynePacketDecoder::kMaxPointsPerPacket);
  std::size_t points = 0;
  const int rounds = 20;
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0; r < rounds; ++r) {
    for (const Packet& p : packets) {
      pts.clear();
      auto info = decoder.decode(p.bytes, VelodyneReturnSelection::kAll, pts);
      ASSERT_TRUE(info.ok());
      points += pts.size();
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rate = static_cast<double>(packets.size()) * rounds / s;
  std::printf("decode throughput: %.0f packets/s (%.1f Mpoints/s), %.0fx the VLP-16 single-return rate\n", rate,
              static_cast<double>(points) / s * 1e-6, rate / 754.0);
  EXPECT_GT(rate, 754.0 * 5);
}

}  // namespace
}  // namespace cairn::drivers
