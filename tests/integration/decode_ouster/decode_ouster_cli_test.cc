#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cairn/drivers/ouster/ouster_capture.h"
#include "cairn/drivers/ouster/ouster_digest.h"
#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/drivers/ouster/ouster_scan_batcher.h"

namespace cairn::drivers {
namespace {

namespace fs = std::filesystem;
const fs::path kSdk = fs::path(CAIRN_SHARED_DATA_DIR) / "ouster-sdk-test-pcaps";
const fs::path kCairn = fs::path(CAIRN_BINARY_DIR) / "tools" / "cli" / "cairn";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("cairn_decode_ouster_" + std::to_string(::getpid()) + "_" + name);
}

// Runs cairn with `args`, stdout to `out`; returns the exit status.
int run_cairn(const std::string& args, const fs::path& out) {
  const std::string cmd = kCairn.string() + " " + args + " > " + out.string() + " 2> " + out.string() + ".err";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(DecodeOusterCli, DigestOutputMatchesEverySdkDigestFile) {
  if (!fs::exists(kCairn)) GTEST_SKIP() << "cairn not built at " << kCairn;
  if (!fs::is_directory(kSdk)) GTEST_SKIP() << "missing " << kSdk;
  int checked = 0;
  for (const auto& e : fs::directory_iterator(kSdk)) {
    const std::string name = e.path().filename().string();
    if (!name.ends_with("_digest.json")) continue;
    const std::string stem = name.substr(0, name.size() - 12);
    SCOPED_TRACE(stem);
    const fs::path out = temp_path(stem + ".json");
    const int rc = run_cairn("decode --sensor ouster " + (kSdk / (stem + ".pcap")).string() + " --metadata " +
                                 (kSdk / (stem + ".json")).string() + " --ouster-digest",
                             out);
    EXPECT_EQ(rc, 0) << slurp(out.string() + ".err");
    auto ours = parse_ouster_digest_json(slurp(out));
    ASSERT_TRUE(ours.ok()) << ours.error().message;
    auto reference = parse_ouster_digest_json(slurp(e.path()));
    ASSERT_TRUE(reference.ok()) << reference.error().message;
    for (const auto& d : compare_ouster_digests(*reference, *ours)) ADD_FAILURE() << d;
    // Same keys in the same order as ouster-sdk writes them in packet_hash.
    std::vector<std::string> ref_keys, our_keys;
    for (const auto& [k, v] : reference->packet_hash.hashes) ref_keys.push_back(k);
    for (const auto& [k, v] : ours->packet_hash.hashes) {
      if (reference->packet_hash.find(k) != nullptr) our_keys.push_back(k);
    }
    EXPECT_EQ(our_keys, ref_keys);
    fs::remove(out);
    fs::remove(out.string() + ".err");
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(DecodeOusterCli, CsvHasOneRowPerNonZeroRangeAndTheAgreedHeader) {
  const fs::path pcap = kSdk / "OS-1-128_v2.3.0_1024x10_lb_n3.pcap";
  const fs::path json = kSdk / "OS-1-128_v2.3.0_1024x10.json";
  if (!fs::exists(kCairn) || !fs::exists(pcap)) GTEST_SKIP() << "cairn or capture missing";
  const fs::path csv = temp_path("lb_n3.csv");
  const fs::path log = temp_path("lb_n3.txt");
  ASSERT_EQ(run_cairn("decode --sensor ouster " + pcap.string() + " --metadata " + json.string() + " --csv " + csv.string(), log),
            0)
      << slurp(log.string() + ".err");

  // Expected rows from the library: non-zero ranges of the three scans.
  const OusterMetadata md = load_ouster_metadata(json);
  auto cap = read_ouster_capture(pcap.string(), md.udp_port_lidar, md.udp_port_imu);
  ASSERT_TRUE(cap.ok());
  OusterScanBatcher b(*OusterPacketFormat::from_metadata(md), md.columns_per_frame);
  std::size_t expected = 0;
  const auto count = [&](const OusterLidarScan& s) {
    for (const auto r : *s.field(OusterField::kRange)) expected += r != 0 ? 1 : 0;
  };
  for (const auto& p : cap->lidar_packets) {
    auto r = b.add_packet(p);
    ASSERT_TRUE(r.ok());
    if (r->has_value()) count(**r);
  }
  count(*b.flush());

  std::ifstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "x,y,z,intensity,ring,azimuth_deg,distance_m,time_s");
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    if (rows % 5000 == 1) {
      // distance_m ≈ |xyz| (within the beam-origin offset), ring in 0..127, azimuth in [0, 360).
      std::vector<double> v;
      std::stringstream ss(line);
      for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
      ASSERT_EQ(v.size(), 8U) << line;
      EXPECT_NEAR(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), v[6], 0.06) << line;
      EXPECT_GE(v[4], 0);
      EXPECT_LE(v[4], 127);
      EXPECT_GE(v[5], 0);
      EXPECT_LT(v[5], 360);
      EXPECT_GT(v[7], 0);
    }
  }
  EXPECT_EQ(rows, expected);
  EXPECT_GT(rows, 100000U);
  EXPECT_NE(slurp(log).find("frames: 3 (3 complete)"), std::string::npos) << slurp(log);
  fs::remove(csv);
  fs::remove(log);
  fs::remove(log.string() + ".err");
}

TEST(DecodeOusterCli, MissingMetadataOrOutputOptionIsAUsageError) {
  if (!fs::exists(kCairn)) GTEST_SKIP() << "cairn not built";
  const fs::path out = temp_path("usage.txt");
  const std::string pcap = (kSdk / "OS-0-32-U1_v2.2.0_1024x10.pcap").string();
  EXPECT_EQ(run_cairn("decode --sensor ouster " + pcap + " --ouster-digest", out), 2);
  // No output option: refused by the dispatcher's option parser (CLI11 validation error code).
  EXPECT_NE(run_cairn("decode --sensor ouster " + pcap + " --metadata " + (kSdk / "OS-0-32-U1_v2.2.0_1024x10.json").string(), out), 0);
  EXPECT_EQ(run_cairn("decode --sensor ouster " + pcap + " --metadata " + pcap + " --ouster-digest", out), 1);  // not JSON
  fs::remove(out);
  fs::remove(out.string() + ".err");
}

}  // namespace
}  // namespace cairn::drivers
