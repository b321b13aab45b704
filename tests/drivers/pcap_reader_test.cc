// PcapReader: link layers, VLAN, IPv4 fragment reassembly, pcapng, skip counters, garbage, and real
// captures (Velodyne and Ouster).

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <vector>

#include "cairn/drivers/pcap/pcap_reader.h"

namespace cairn::drivers {
namespace {

using Bytes = std::vector<std::uint8_t>;

void be16(Bytes& b, unsigned v) {
  b.push_back(static_cast<std::uint8_t>(v >> 8));
  b.push_back(static_cast<std::uint8_t>(v & 0xFF));
}
void le32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF));
}
void be32(Bytes& b, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) b.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF));
}

Bytes ipv4(unsigned protocol, const Bytes& payload, unsigned id = 1, unsigned flags_offset = 0) {
  Bytes b = {0x45, 0};
  be16(b, static_cast<unsigned>(20 + payload.size()));
  be16(b, id);
  be16(b, flags_offset);
  b.push_back(64);
  b.push_back(static_cast<std::uint8_t>(protocol));
  be16(b, 0);
  for (std::uint8_t x : {192, 168, 1, 201, 192, 168, 1, 100}) b.push_back(x);
  b.insert(b.end(), payload.begin(), payload.end());
  return b;
}
Bytes udp(unsigned src, unsigned dst, const Bytes& data) {
  Bytes b;
  be16(b, src);
  be16(b, dst);
  be16(b, static_cast<unsigned>(8 + data.size()));
  be16(b, 0);
  b.insert(b.end(), data.begin(), data.end());
  return b;
}
Bytes ethernet(const Bytes& ip, unsigned ether_type = 0x0800, int vlans = 0) {
  Bytes b(12, 0xAA);
  for (int i = 0; i < vlans; ++i) {
    be16(b, i == 0 && vlans > 1 ? 0x88A8 : 0x8100);
    be16(b, 5);
  }
  be16(b, ether_type);
  b.insert(b.end(), ip.begin(), ip.end());
  while (b.size() < 60) b.push_back(0);  // Ethernet padding must be ignored via IP total length
  return b;
}
Bytes pattern(std::size_t n) {
  Bytes d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = static_cast<std::uint8_t>(i * 7 + 3);
  return d;
}

struct PcapBuilder {
  Bytes bytes;
  explicit PcapBuilder(std::uint32_t link, std::uint32_t magic = 0xA1B2C3D4) {
    le32(bytes, magic);
    be16(bytes, 0x0200);  // version 2.4 little-endian: 02 00 04 00
    bytes[4] = 2;
    bytes[5] = 0;
    bytes.push_back(4);
    bytes.push_back(0);
    le32(bytes, 0);
    le32(bytes, 0);
    le32(bytes, 262144);
    le32(bytes, link);
  }
  void add(const Bytes& frame, std::uint32_t sec = 100, std::uint32_t frac = 5) {
    le32(bytes, sec);
    le32(bytes, frac);
    le32(bytes, static_cast<std::uint32_t>(frame.size()));
    le32(bytes, static_cast<std::uint32_t>(frame.size()));
    bytes.insert(bytes.end(), frame.begin(), frame.end());
  }
};

std::vector<std::pair<UdpDatagram, Bytes>> read_all(const Bytes& file, PcapStats* stats = nullptr, bool* error = nullptr) {
  std::vector<std::pair<UdpDatagram, Bytes>> out;
  auto reader = PcapReader::from_memory(std::as_bytes(std::span<const std::uint8_t>(file)));
  if (!reader) {
    if (error != nullptr) *error = true;
    return out;
  }
  auto r = (*reader)->for_each([&](const UdpDatagram& d) {
    Bytes payload(d.payload.size());
    std::memcpy(payload.data(), d.payload.data(), payload.size());
    out.emplace_back(d, payload);
  });
  if (error != nullptr) *error = !r.ok();
  if (stats != nullptr) *stats = (*reader)->stats();
  return out;
}

TEST(PcapReader, ReadsUdpOverEthernetWithVlanTagsAndCountsSkippedFrames) {
  PcapBuilder f(1);
  f.add(ethernet(ipv4(17, udp(2368, 2368, pattern(1206)))), 100, 250);
  f.add(ethernet(ipv4(17, udp(8308, 8308, pattern(512))), 0x0800, 1));
  f.add(ethernet(ipv4(17, udp(7502, 7502, pattern(10))), 0x0800, 2));
  f.add(ethernet(ipv4(6, pattern(40))));                 // TCP
  f.add(ethernet(pattern(28), 0x0806));                  // ARP
  Bytes cut = ethernet(ipv4(17, udp(1, 2, pattern(100))));
  cut.resize(60);
  f.add(cut);                                            // truncated by snaplen: UDP length too long
  PcapStats stats;
  const auto got = read_all(f.bytes, &stats);
  ASSERT_EQ(got.size(), 3U);
  EXPECT_EQ(got[0].first.dst_port, 2368);
  EXPECT_EQ(got[0].second, pattern(1206));
  EXPECT_EQ(got[0].first.capture_time.ns(), 100'000'250'000LL);
  EXPECT_EQ(got[0].first.src_ip, (std::array<std::uint8_t, 4>{192, 168, 1, 201}));
  EXPECT_EQ(got[1].second.size(), 512U);
  EXPECT_EQ(got[2].second, pattern(10));
  EXPECT_EQ(stats.frames, 6U);
  EXPECT_EQ(stats.skipped_non_udp, 1U);
  EXPECT_EQ(stats.skipped_non_ip, 1U);
  EXPECT_EQ(stats.skipped_truncated, 1U);
}

TEST(PcapReader, ReassemblesOutOfOrderIpv4Fragments) {
  const Bytes datagram = udp(7502, 7502, pattern(12608));
  PcapBuilder f(1);
  // Fragments of 1480 bytes (MTU 1500), delivered last-first, interleaved with another datagram.
  std::vector<Bytes> frags;
  for (std::size_t off = 0; off < datagram.size(); off += 1480) {
    const std::size_t n = std::min<std::size_t>(1480, datagram.size() - off);
    const bool more = off + n < datagram.size();
    frags.push_back(ethernet(ipv4(17, Bytes(datagram.begin() + static_cast<long>(off), datagram.begin() + static_cast<long>(off + n)), 77,
                                  (more ? 0x2000U : 0U) | static_cast<unsigned>(off / 8))));
  }
  f.add(frags.back());
  f.add(ethernet(ipv4(17, udp(2368, 2368, pattern(20)), 78)));
  for (std::size_t i = 0; i + 1 < frags.size(); ++i) f.add(frags[i]);
  PcapStats stats;
  const auto got = read_all(f.bytes, &stats);
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[1].first.dst_port, 7502);
  EXPECT_EQ(got[1].second, pattern(12608));
  EXPECT_EQ(stats.fragments, frags.size());
  EXPECT_EQ(stats.reassembled, 1U);
}

TEST(PcapReader, CountsInconsistentFragmentsAsBad) {
  PcapBuilder f(1);
  f.add(ethernet(ipv4(17, pattern(100), 5, 0x2000)));  // MF with a length that is not a multiple of 8
  f.add(ethernet(ipv4(17, pattern(80), 6, 0x2000 | 10)));
  f.add(ethernet(ipv4(17, pattern(8), 6, 5)));          // last fragment ends before data already seen
  PcapStats stats;
  EXPECT_TRUE(read_all(f.bytes, &stats).empty());
  EXPECT_EQ(stats.skipped_bad_fragment, 2U);
}

TEST(PcapReader, ReadsLinuxCookedRawIpAndNanosecondCaptures) {
  PcapBuilder sll(113);
  Bytes frame(14, 0);
  be16(frame, 0x0800);
  const Bytes ip = ipv4(17, udp(1, 2368, pattern(30)));
  frame.insert(frame.end(), ip.begin(), ip.end());
  sll.add(frame);
  EXPECT_EQ(read_all(sll.bytes).size(), 1U);

  PcapBuilder raw(101, 0xA1B23C4D);
  raw.add(ip, 7, 123456789);
  const auto got = read_all(raw.bytes);
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].first.capture_time.ns(), 7'123'456'789LL);
}

TEST(PcapReader, ReadsBigEndianClassicPcap) {
  Bytes b;
  be32(b, 0xA1B2C3D4);
  be16(b, 2);
  be16(b, 4);
  be32(b, 0);
  be32(b, 0);
  be32(b, 65535);
  be32(b, 1);
  const Bytes frame = ethernet(ipv4(17, udp(5, 6, pattern(9))));
  be32(b, 3);
  be32(b, 4);
  be32(b, static_cast<std::uint32_t>(frame.size()));
  be32(b, static_cast<std::uint32_t>(frame.size()));
  b.insert(b.end(), frame.begin(), frame.end());
  const auto got = read_all(b);
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].first.capture_time.ns(), 3'000'004'000LL);
}

TEST(PcapReader, ReadsPcapngEnhancedPacketsWithTimestampResolution) {
  Bytes b;
  le32(b, 0x0A0D0D0A);
  le32(b, 28);
  le32(b, 0x1A2B3C4D);
  b.insert(b.end(), {1, 0, 0, 0});
  le32(b, 0xFFFFFFFF);
  le32(b, 0xFFFFFFFF);
  le32(b, 28);
  // IDB with if_tsresol = 9 (ns).
  le32(b, 1);
  le32(b, 32);
  b.insert(b.end(), {1, 0, 0, 0});
  le32(b, 65535);
  b.insert(b.end(), {9, 0, 1, 0, 9, 0, 0, 0});
  b.insert(b.end(), {0, 0, 0, 0});
  le32(b, 32);
  const Bytes frame = ethernet(ipv4(17, udp(2368, 2368, pattern(13))));
  const std::uint64_t ts = 1'234'567'890'123ULL;
  const std::size_t padded = (frame.size() + 3) & ~std::size_t{3};
  le32(b, 6);
  le32(b, static_cast<std::uint32_t>(32 + padded));
  le32(b, 0);
  le32(b, static_cast<std::uint32_t>(ts >> 32));
  le32(b, static_cast<std::uint32_t>(ts & 0xFFFFFFFF));
  le32(b, static_cast<std::uint32_t>(frame.size()));
  le32(b, static_cast<std::uint32_t>(frame.size()));
  b.insert(b.end(), frame.begin(), frame.end());
  b.resize(b.size() + padded - frame.size(), 0);
  le32(b, static_cast<std::uint32_t>(32 + padded));
  const auto got = read_all(b);
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].first.capture_time.ns(), 1'234'567'890'123LL);
  EXPECT_EQ(got[0].second, pattern(13));
}

TEST(PcapReader, RejectsNonPcapAndSurvivesDamagedRecords) {
  bool error = false;
  read_all(pattern(100), nullptr, &error);
  EXPECT_TRUE(error);
  PcapBuilder f(1);
  f.add(ethernet(ipv4(17, udp(1, 2, pattern(5)))));
  le32(f.bytes, 1);
  le32(f.bytes, 2);
  le32(f.bytes, 0x7FFFFFFF);  // absurd captured length
  le32(f.bytes, 10);
  PcapStats stats;
  const auto got = read_all(f.bytes, &stats, &error);
  EXPECT_EQ(got.size(), 1U);
  EXPECT_TRUE(error);
  PcapBuilder g(1);
  g.add(ethernet(ipv4(17, udp(1, 2, pattern(5)))));
  g.bytes.resize(g.bytes.size() - 3);  // cut-off last record
  const auto got2 = read_all(g.bytes, &stats, &error);
  EXPECT_TRUE(got2.empty());
  EXPECT_FALSE(error);
  EXPECT_EQ(stats.skipped_truncated, 1U);
}

std::map<std::pair<std::uint16_t, std::size_t>, std::size_t> census(const std::string& path, PcapStats& stats) {
  std::map<std::pair<std::uint16_t, std::size_t>, std::size_t> counts;
  auto reader = PcapReader::open(path);
  EXPECT_TRUE(reader.ok());
  if (!reader) return counts;
  auto r = (*reader)->for_each([&](const UdpDatagram& d) { ++counts[{d.dst_port, d.payload.size()}]; });
  EXPECT_TRUE(r.ok());
  stats = (*reader)->stats();
  return counts;
}

TEST(PcapReader, DeliversWholeOusterLidarPacketsFromRealCaptures) {
  const std::string a = std::string(CAIRN_SHARED_DATA_DIR) + "/lidar-pcaps-rust-lidar-utils/ouster_example.pcap";
  const std::string b = std::string(CAIRN_SHARED_DATA_DIR) + "/ouster-sdk-test-pcaps/OS-1-64_1024x10_fw20.pcap";
  if (!std::ifstream(a).good() || !std::ifstream(b).good()) GTEST_SKIP() << "missing Ouster captures";
  PcapStats stats;
  auto ca = census(a, stats);
  EXPECT_EQ((ca[{7502, 12608}]), 100U);
  std::printf("ouster_example.pcap: %llu frames, %llu fragments, %llu reassembled\n",
              static_cast<unsigned long long>(stats.frames), static_cast<unsigned long long>(stats.fragments),
              static_cast<unsigned long long>(stats.reassembled));
  auto cb = census(b, stats);
  EXPECT_EQ((cb[{7502, 12608}]), 64U);
  EXPECT_EQ((cb[{7503, 48}]), 11U);
}

TEST(PcapReader, CountsVelodyneDataAndPositionPacketsOfRealCaptures) {
  struct Case {
    const char* file;
    std::size_t data, position, truncated;
  };
  const Case cases[] = {{"velodyne-veloview-testdata/vlp-16-test-90deg-1-50-frames.pcap", 1902, 367, 0},
                        {"velodyne-veloview-testdata/monterey-first-100-packets.pcap", 2702, 299, 0},
                        {"lidar-pcaps-rust-lidar-utils/velodyne_vlp16.pcap", 84, 16, 0},
                        {"lidar-pcaps-rust-lidar-utils/hdl32_example.pcap", 876, 100, 0},
                        {"lidar-pcaps-rust-lidar-utils/velodyne_example.pcap", 84, 0, 0},
                        {"velodyne-btlad-scanparser/my.pcap", 41, 36, 1}};  // file ends inside its last record
  for (const Case& c : cases) {
    const std::string path = std::string(CAIRN_SHARED_DATA_DIR) + "/" + c.file;
    if (!std::ifstream(path).good()) GTEST_SKIP() << "missing " << path;
    PcapStats stats;
    auto counts = census(path, stats);
    EXPECT_EQ((counts[{2368, 1206}]), c.data) << c.file;
    EXPECT_EQ((counts[{8308, 512}]), c.position) << c.file;
    EXPECT_EQ(stats.skipped_truncated, c.truncated) << c.file;
  }
}

}  // namespace
}  // namespace cairn::drivers
