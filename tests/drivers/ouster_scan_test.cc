// Frame assembly from real captures and from synthetic packet streams with loss, reordering and
// re-initialisation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cairn/drivers/ouster/ouster_capture.h"
#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/drivers/ouster/ouster_scan_batcher.h"

namespace cairn::drivers {
namespace {

namespace fs = std::filesystem;
const fs::path kSdk = fs::path(CAIRN_SHARED_DATA_DIR) / "ouster-sdk-test-pcaps";
const fs::path kRust = fs::path(CAIRN_SHARED_DATA_DIR) / "lidar-pcaps-rust-lidar-utils";

struct Decoded {
  OusterMetadata md;
  std::vector<OusterLidarScan> scans;
  OusterBatcherStats stats;
  std::size_t packets = 0;
};

Decoded decode(const fs::path& pcap, const fs::path& json) {
  Decoded d;
  d.md = load_ouster_metadata(json);
  auto cap = read_ouster_capture(pcap.string(), d.md.udp_port_lidar, d.md.udp_port_imu);
  EXPECT_TRUE(cap.ok());
  if (!cap) return d;
  d.packets = cap->lidar_packets.size();
  auto format = OusterPacketFormat::from_metadata(d.md);
  EXPECT_TRUE(format.ok());
  if (!format) return d;
  OusterScanBatcher b(*format, d.md.columns_per_frame);
  for (const auto& p : cap->lidar_packets) {
    auto r = b.add_packet(p);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    if (r && r->has_value()) d.scans.push_back(std::move(**r));
  }
  if (auto last = b.flush()) d.scans.push_back(std::move(*last));
  d.stats = b.stats();
  return d;
}

std::size_t count_lines(const fs::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) ++n;
  }
  return n;
}

TEST(OusterScanBatcher, CaptureWithOusterPosesGivesOneCompleteScanPerPose) {
  const fs::path pcap = kSdk / "OS-1-128_v2.3.0_1024x10_lb_n3.pcap";
  const fs::path poses = kSdk / "OS-1-128_v2.3.0_1024x10_lb_n3_poses_kitti.txt";
  if (!fs::exists(pcap) || !fs::exists(poses)) GTEST_SKIP() << "missing lb_n3 capture or poses";
  const Decoded d = decode(pcap, kSdk / "OS-1-128_v2.3.0_1024x10.json");
  const std::size_t pose_count = count_lines(poses);
  ASSERT_EQ(pose_count, 3U);
  ASSERT_EQ(d.scans.size(), pose_count);
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    const auto& s = d.scans[i];
    SCOPED_TRACE(i);
    EXPECT_TRUE(s.complete(d.md.column_window[0], d.md.column_window[1]));
    EXPECT_EQ(s.valid_columns, 1024U);
    EXPECT_EQ(s.packets, 64U);
    EXPECT_EQ(s.init_id, d.md.initialization_id);  // header init id = metadata's
    if (i > 0) {
      EXPECT_EQ(s.frame_id, d.scans[i - 1].frame_id + 1);
      // 10 Hz: a frame later by 100 ms (±1 ms).
      const auto dt = static_cast<std::int64_t>(s.timestamp_ns[0] - d.scans[i - 1].timestamp_ns[0]);
      EXPECT_NEAR(static_cast<double>(dt), 100e6, 1e6);
    }
    // Column times spaced by 1 / (10 Hz · 1024) = 97.66 µs on average.
    const double span = static_cast<double>(s.timestamp_ns[1023] - s.timestamp_ns[0]);
    EXPECT_NEAR(span / 1023.0, 97656.25, 500.0);
    // Low-data-rate ranges are multiples of 8 mm.
    for (const std::uint32_t r : *s.field(OusterField::kRange)) ASSERT_EQ(r % 8, 0U);
  }
  EXPECT_EQ(d.stats.packets_rejected, 0U);
  EXPECT_EQ(d.stats.frames_completed, 3U);
}

TEST(OusterScanBatcher, LegacyFw20CaptureWithReducedMetadataIsExactlyOneFrame) {
  const fs::path pcap = kSdk / "OS-1-64_1024x10_fw20.pcap";
  if (!fs::exists(pcap)) GTEST_SKIP() << "missing " << pcap;
  const Decoded d = decode(pcap, kSdk / "OS-1-64_sensor_config_reduced.json");
  ASSERT_EQ(d.scans.size(), 1U);  // as ouster-sdk's own test expects
  EXPECT_EQ(d.scans[0].valid_columns, 1024U);
  EXPECT_EQ(d.scans[0].field(OusterField::kRange)->size(), 64U * 1024U);
}

TEST(OusterScanBatcher, RustLidarUtilsLegacyCaptureGivesPartialFullPartialFrames) {
  const fs::path pcap = kRust / "ouster_example.pcap";
  if (!fs::exists(pcap)) GTEST_SKIP() << "missing " << pcap;
  const Decoded d = decode(pcap, kRust / "ouster_example.json");
  EXPECT_EQ(d.packets, 100U);
  // The capture starts at measurement id 800 of frame 12072 (14 packets), holds all of frame 12073
  // and ends in frame 12074 after 22 packets.
  ASSERT_EQ(d.scans.size(), 3U);
  EXPECT_EQ(d.scans[0].frame_id, 12072U);
  EXPECT_EQ(d.scans[0].valid_columns, 14U * 16U);
  EXPECT_EQ(d.scans[0].measurement_id[800], 800);
  EXPECT_EQ(d.scans[0].status[799], 0U);
  EXPECT_TRUE(d.scans[1].complete(0, 1023));
  EXPECT_FALSE(d.scans[2].complete(0, 1023));
  EXPECT_EQ(d.scans[2].valid_columns, 22U * 16U);
}

TEST(OusterScanBatcher, FusaCaptureHeaderCarriesMetadataIdentity) {
  const fs::path pcap = kSdk / "OS-1-128_767798045_1024x10_20230712_120049.pcap";
  if (!fs::exists(pcap)) GTEST_SKIP() << "missing " << pcap;
  const Decoded d = decode(pcap, kSdk / "OS-1-128_767798045_1024x10_20230712_120049.json");
  ASSERT_EQ(d.scans.size(), 1U);
  EXPECT_EQ(d.scans[0].packets, 8U);
  EXPECT_EQ(d.scans[0].valid_columns, 128U);  // partial frame
  EXPECT_FALSE(d.scans[0].complete(d.md.column_window[0], d.md.column_window[1]));
  EXPECT_EQ(d.scans[0].init_id, d.md.initialization_id);
  auto cap = read_ouster_capture(pcap.string(), 7502, 7503);
  ASSERT_TRUE(cap.ok());
  auto f = OusterPacketFormat::from_metadata(d.md);
  ASSERT_TRUE(f.ok());
  auto h = f->parse_header(cap->lidar_packets[0]);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(std::to_string(h->serial_number), d.md.prod_sn);
}

// Synthetic LEGACY stream: H = 2, W = 64, 16 columns per packet (4 packets per frame).
class SyntheticStream : public ::testing::Test {
 protected:
  SyntheticStream() : format_(*OusterPacketFormat::create(OusterLidarProfile::kLegacy, 2, 16)) {}

  std::vector<std::byte> packet(std::uint16_t frame, int first_column, bool valid = true) const {
    std::vector<std::byte> p(format_.packet_size());
    const auto put = [&](std::size_t off, std::uint64_t v, std::size_t n) {
      for (std::size_t i = 0; i < n; ++i) p[off + i] = static_cast<std::byte>((v >> (8 * i)) & 0xFF);
    };
    for (int c = 0; c < 16; ++c) {
      const std::size_t base = static_cast<std::size_t>(c) * format_.column_size();
      const int m = first_column + c;
      put(base, 1'000'000ULL * frame + static_cast<std::uint64_t>(m), 8);
      put(base + 8, static_cast<std::uint64_t>(m), 2);
      put(base + 10, frame, 2);
      put(base + format_.column_size() - 4, valid ? 0xFFFFFFFFU : 0U, 4);
      for (int r = 0; r < 2; ++r) put(format_.pixel_offset(c, r), 1000U + static_cast<unsigned>(100 * r + m), 4);
    }
    return p;
  }

  OusterPacketFormat format_;
};

TEST_F(SyntheticStream, LostPacketLeavesItsColumnsZeroAndTheFrameIncomplete) {
  OusterScanBatcher b(format_, 64);
  for (int first : {0, 16, 48}) ASSERT_TRUE(b.add_packet(packet(7, first)).ok());
  auto next = b.add_packet(packet(8, 0));
  ASSERT_TRUE(next.ok());
  ASSERT_TRUE(next->has_value());
  const OusterLidarScan& s = **next;
  EXPECT_EQ(s.frame_id, 7U);
  EXPECT_EQ(s.valid_columns, 48U);
  EXPECT_FALSE(s.complete(0, 63));
  EXPECT_TRUE(s.complete(0, 31));
  EXPECT_EQ(s.status[40], 0U);
  EXPECT_EQ(s.timestamp_ns[40], 0U);
  EXPECT_EQ((*s.field(OusterField::kRange))[40], 0U);
  EXPECT_EQ((*s.field(OusterField::kRange))[50], 1050U);
  EXPECT_EQ((*s.field(OusterField::kRange))[64 + 50], 1150U);  // row 1
  EXPECT_EQ(s.timestamp_ns[50], 7'000'050U);
}

TEST_F(SyntheticStream, LatePacketOfThePreviousFrameIsDropped) {
  OusterScanBatcher b(format_, 64);
  ASSERT_TRUE(b.add_packet(packet(7, 0)).ok());
  auto r = b.add_packet(packet(8, 0));
  ASSERT_TRUE(r.ok() && r->has_value());
  auto late = b.add_packet(packet(7, 16));
  ASSERT_TRUE(late.ok());
  EXPECT_FALSE(late->has_value());
  EXPECT_EQ(b.stats().packets_reordered_dropped, 1U);
  auto s = b.flush();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->frame_id, 8U);
  EXPECT_EQ(s->valid_columns, 16U);
}

TEST_F(SyntheticStream, FrameIdWrapStartsANewFrame) {
  OusterScanBatcher b(format_, 64);
  ASSERT_TRUE(b.add_packet(packet(65535, 0)).ok());
  auto r = b.add_packet(packet(0, 0));
  ASSERT_TRUE(r.ok() && r->has_value());
  EXPECT_EQ((*r)->frame_id, 65535U);
  EXPECT_FALSE(b.flush() == std::nullopt);
  EXPECT_FALSE(b.flush().has_value());  // nothing in progress after a flush
}

TEST_F(SyntheticStream, InvalidColumnsAndMalformedPacketsAreCountedAndSkipped) {
  OusterScanBatcher b(format_, 64);
  ASSERT_TRUE(b.add_packet(packet(3, 0, /*valid=*/false)).ok());
  EXPECT_EQ(b.stats().columns_invalid, 16U);
  auto bad = b.add_packet(std::vector<std::byte>(100));
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(b.stats().packets_rejected, 1U);
  auto out_of_range = packet(3, 60);  // measurement ids 60..75, W = 64
  ASSERT_TRUE(b.add_packet(out_of_range).ok());
  EXPECT_EQ(b.stats().columns_out_of_range, 12U);
  auto s = b.flush();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->valid_columns, 4U);
}

TEST_F(SyntheticStream, RecycledScanStorageNeverLeaksTheOldFrameIntoMissingColumns) {
  OusterScanBatcher b(format_, 64);
  for (int first : {0, 16, 32, 48}) ASSERT_TRUE(b.add_packet(packet(1, first)).ok());
  auto full = b.flush();
  ASSERT_TRUE(full.has_value());
  EXPECT_EQ(full->valid_columns, 64U);
  b.recycle(std::move(*full));
  ASSERT_TRUE(b.add_packet(packet(2, 16)).ok());  // only columns 16..31 this time
  auto partial = b.flush();
  ASSERT_TRUE(partial.has_value());
  EXPECT_EQ(partial->valid_columns, 16U);
  const auto& range = *partial->field(OusterField::kRange);
  for (int m = 0; m < 64; ++m) {
    const bool present = m >= 16 && m < 32;
    EXPECT_EQ(range[static_cast<std::size_t>(m)], present ? 1000U + static_cast<unsigned>(m) : 0U) << m;
    EXPECT_EQ(partial->timestamp_ns[static_cast<std::size_t>(m)], present ? 2'000'000U + static_cast<unsigned>(m) : 0U);
  }
}

TEST(OusterScanBatcher, InitIdChangeFinishesTheFrame) {
  auto f = *OusterPacketFormat::create(OusterLidarProfile::kRng19Rfl8Sig16Nir16, 1, 16);
  OusterScanBatcher b(f, 16);
  std::vector<std::byte> p(f.packet_size());
  p[0] = std::byte{1};
  p[2] = std::byte{5};  // frame 5
  p[4] = std::byte{0x11};
  ASSERT_TRUE(b.add_packet(p).ok());
  p[4] = std::byte{0x12};  // same frame id, new init id
  auto r = b.add_packet(p);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->has_value());
  EXPECT_EQ(b.stats().init_id_changes, 1U);
}

TEST(OusterScanBatcher, RefusesAFieldTheProfileLacks) {
  auto f = *OusterPacketFormat::create(OusterLidarProfile::kRng15Rfl8Nir8, 16, 16);
  EXPECT_THROW(OusterScanBatcher(f, 1024, {OusterField::kSignal}), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::drivers
