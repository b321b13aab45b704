#pragma once
// ouster-sdk's stream digest (python/src/ouster/sdk/core/_digest.py, the `*_digest.json` files next to
// its test captures), recomputed from our decode so it can be compared exactly:
//  packet_hash: one MD5 per key over all lidar packets in order — per packet the column headers as
//    arrays of columns_per_packet values (TIMESTAMP u64, ENCODER_COUNT u32, MEASUREMENT_ID u16,
//    STATUS u32, FRAME_ID u16 = the LEGACY per-column frame id, else 0), and every field of the
//    profile as an H × columns_per_packet row-major array in its packet width (u8/u16/u32);
//  scans: per frame FRAME_ID (decimal text) and MD5s of TIMESTAMP (W × u64), STATUS (W × u64),
//    MEASUREMENT_ID (W × u16), ENCODER_COUNT (W × u64) and each scan field as the staggered H×W
//    row-major array in its scan width (ouster_scan_field_width_bytes). All little-endian.
// Frames are cut by OusterScanBatcher; the last (possibly partial) frame is included, as the SDK does.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cairn/core/md5.h"
#include "cairn/core/result.h"
#include "cairn/drivers/ouster/ouster_lidar_scan.h"
#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/drivers/ouster/ouster_packet_format.h"

namespace cairn::drivers {

// Key → value, in insertion order (the order the SDK writes them).
struct OusterFieldDigest {
  std::vector<std::pair<std::string, std::string>> hashes;
  const std::string* find(std::string_view key) const;
};

struct OusterStreamDigest {
  OusterFieldDigest packet_hash;
  std::vector<OusterFieldDigest> scans;
};

// Incremental packet_hash over lidar packets.
class OusterPacketDigester {
 public:
  explicit OusterPacketDigester(OusterPacketFormat format);
  // Error (packet not hashed) when parse_header rejects it.
  Result<void> add(std::span<const std::byte> packet);
  OusterFieldDigest finish();

 private:
  OusterPacketFormat format_;
  std::vector<std::pair<std::string, Md5>> md5s_;
  std::vector<std::byte> scratch_;
};

OusterFieldDigest ouster_scan_digest(const OusterLidarScan& scan);

// The whole stream digest of a sequence of lidar packets (UDP payloads, capture order). Packets the
// format rejects are skipped and counted in `rejected` (when given).
Result<OusterStreamDigest> ouster_stream_digest(const OusterMetadata& metadata,
                                                std::span<const std::vector<std::byte>> lidar_packets,
                                                std::size_t* rejected = nullptr);

// JSON text like the SDK's files: {"packet_hash": {...}, "scans": [{...}, ...]}, indented by 4.
std::string to_json(const OusterStreamDigest& digest);
// Reads such a file (also accepts "frames" instead of "scans"); Error names the key path.
Result<OusterStreamDigest> parse_ouster_digest_json(std::string_view json_text);

// Differences of `actual` from `reference`: scan count, and every reference key that is missing in
// or differs from `actual` (extra keys in `actual` are fine). Empty = match.
std::vector<std::string> compare_ouster_digests(const OusterStreamDigest& reference, const OusterStreamDigest& actual);

}  // namespace cairn::drivers
