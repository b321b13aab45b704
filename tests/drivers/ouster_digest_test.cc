// Every `*_digest.json` in ouster-sdk-test-pcaps (ground truth written by ouster-sdk from the same
// captures) must be reproduced exactly by our decode: packet-level field hashes and per-scan field
// hashes (see ouster_digest.h for the layout).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cairn/drivers/ouster/ouster_capture.h"
#include "cairn/drivers/ouster/ouster_digest.h"
#include "cairn/drivers/ouster/ouster_metadata.h"

namespace cairn::drivers {
namespace {

namespace fs = std::filesystem;

const fs::path kDir = fs::path(CAIRN_SHARED_DATA_DIR) / "ouster-sdk-test-pcaps";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<fs::path> digest_files() {
  std::vector<fs::path> out;
  if (!fs::is_directory(kDir)) return out;
  for (const auto& e : fs::directory_iterator(kDir)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 12 && name.ends_with("_digest.json")) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

OusterStreamDigest decode_digest(const fs::path& digest_path, std::size_t* lidar_packets = nullptr) {
  const std::string stem = digest_path.filename().string().substr(0, digest_path.filename().string().size() - 12);
  const fs::path pcap = kDir / (stem + ".pcap");
  const fs::path json = kDir / (stem + ".json");
  const OusterMetadata md = load_ouster_metadata(json);
  auto capture = read_ouster_capture(pcap.string(), md.udp_port_lidar, md.udp_port_imu);
  EXPECT_TRUE(capture.ok()) << (capture.ok() ? "" : capture.error().message);
  if (!capture) return {};
  if (lidar_packets != nullptr) *lidar_packets = capture->lidar_packets.size();
  std::size_t rejected = 0;
  auto digest = ouster_stream_digest(md, capture->lidar_packets, &rejected);
  EXPECT_TRUE(digest.ok()) << (digest.ok() ? "" : digest.error().message);
  EXPECT_EQ(rejected, 0U);
  return digest ? *digest : OusterStreamDigest{};
}

TEST(OusterDigest, EveryReferenceDigestInTheSdkCapturesMatchesExactly) {
  const auto files = digest_files();
  if (files.empty()) GTEST_SKIP() << "no *_digest.json under " << kDir;
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    auto reference = parse_ouster_digest_json(slurp(f));
    ASSERT_TRUE(reference.ok()) << reference.error().message;
    ASSERT_FALSE(reference->scans.empty());
    std::size_t packets = 0;
    const OusterStreamDigest ours = decode_digest(f, &packets);
    EXPECT_GT(packets, 0U);
    const auto diffs = compare_ouster_digests(*reference, ours);
    for (const auto& d : diffs) ADD_FAILURE() << d;
    // Every key of the reference was compared, including ENCODER_COUNT (the SDK's own check skips it).
    EXPECT_GE(ours.packet_hash.hashes.size(), reference->packet_hash.hashes.size());
  }
}

TEST(OusterDigest, ChangingOneRangeBitChangesTheRangeHashesOnly) {
  const auto files = digest_files();
  if (files.empty()) GTEST_SKIP() << "no *_digest.json under " << kDir;
  const fs::path f = files.front();
  const std::string stem = f.filename().string().substr(0, f.filename().string().size() - 12);
  const OusterMetadata md = load_ouster_metadata(kDir / (stem + ".json"));
  auto capture = read_ouster_capture((kDir / (stem + ".pcap")).string(), md.udp_port_lidar, md.udp_port_imu);
  ASSERT_TRUE(capture.ok());
  auto packets = capture->lidar_packets;
  auto reference = ouster_stream_digest(md, packets);
  ASSERT_TRUE(reference.ok());
  auto format = OusterPacketFormat::from_metadata(md);
  ASSERT_TRUE(format.ok());
  // Lowest range bit of pixel (column 3, row 5) of packet 7 (every profile keeps range in the low bits
  // of the first pixel word, after the low-data-rate scaling).
  const std::size_t off = format->pixel_offset(3, 5);
  packets[7][off + 1] ^= std::byte{0x01};
  auto changed = ouster_stream_digest(md, packets);
  ASSERT_TRUE(changed.ok());
  EXPECT_NE(*changed->packet_hash.find("RANGE"), *reference->packet_hash.find("RANGE"));
  EXPECT_NE(*changed->scans[0].find("RANGE"), *reference->scans[0].find("RANGE"));
  EXPECT_EQ(*changed->scans[0].find("TIMESTAMP"), *reference->scans[0].find("TIMESTAMP"));
  EXPECT_EQ(*changed->packet_hash.find("MEASUREMENT_ID"), *reference->packet_hash.find("MEASUREMENT_ID"));
}

TEST(OusterDigest, JsonRoundTripKeepsKeyOrderAndValues) {
  OusterStreamDigest d;
  d.packet_hash.hashes = {{"TIMESTAMP", "aa"}, {"RANGE", "bb"}};
  d.scans.push_back(OusterFieldDigest{{{"FRAME_ID", "12"}, {"RANGE", "cc"}}});
  auto back = parse_ouster_digest_json(to_json(d));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->packet_hash.hashes, d.packet_hash.hashes);
  ASSERT_EQ(back->scans.size(), 1U);
  EXPECT_EQ(back->scans[0].hashes, d.scans[0].hashes);
  EXPECT_TRUE(compare_ouster_digests(d, *back).empty());
  back->scans[0].hashes[1].second = "dd";
  EXPECT_EQ(compare_ouster_digests(d, *back).size(), 1U);
}

TEST(OusterDigest, MalformedDigestJsonIsRejectedWithKeyPath) {
  auto r = parse_ouster_digest_json(R"({"packet_hash": {"RANGE": 3}})");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("packet_hash.RANGE"), std::string::npos) << r.error().message;
  EXPECT_FALSE(parse_ouster_digest_json("[1,2]").ok());
}

}  // namespace
}  // namespace cairn::drivers
