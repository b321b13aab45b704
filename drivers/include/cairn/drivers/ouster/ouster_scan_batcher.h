#pragma once
// Assembles Ouster lidar packets into frames (OusterLidarScan), following ouster-sdk's ScanBatcher:
//  * a packet whose frame id differs from the frame in progress (or whose init id differs: the sensor
//    re-initialised) finishes that frame, which is returned, and starts the next one;
//  * a packet of the previous frame (frame id = current − 1, wrapping) arriving late is dropped;
//  * columns with status bit 0 clear or a measurement id ≥ W are skipped (left zero), as are the
//    columns of lost packets — the scan says how many columns it holds (valid_columns);
//  * flush() returns the frame in progress at the end of a stream (possibly incomplete).
// Malformed packets (wrong size for the profile, wrong packet type) are rejected with a reason and
// counted; they never change the frame in progress. Not thread-safe; one batcher per sensor stream.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/drivers/ouster/ouster_lidar_scan.h"
#include "cairn/drivers/ouster/ouster_packet_format.h"

namespace cairn::drivers {

struct OusterBatcherStats {
  std::uint64_t packets_accepted = 0;
  std::uint64_t packets_rejected = 0;        // parse_header failed (size, type)
  std::uint64_t packets_reordered_dropped = 0;
  std::uint64_t columns_invalid = 0;         // status bit 0 clear
  std::uint64_t columns_out_of_range = 0;    // measurement id >= W
  std::uint64_t frames_completed = 0;        // returned by add_packet() or flush()
  std::uint64_t init_id_changes = 0;
};

class OusterScanBatcher {
 public:
  // `fields` empty = the profile's default scan fields (OusterPacketFormat::default_scan_fields()).
  // Throws std::invalid_argument for columns_per_frame < 1 or a field the profile lacks (start-up).
  OusterScanBatcher(OusterPacketFormat format, int columns_per_frame, std::vector<OusterField> fields = {});

  // Adds one lidar packet (UDP payload). Returns the finished previous frame when this packet starts a
  // new one, std::nullopt otherwise; Error when the packet is rejected.
  Result<std::optional<OusterLidarScan>> add_packet(std::span<const std::byte> packet);
  // The frame in progress, if any packet was added since the last frame was returned.
  std::optional<OusterLidarScan> flush();
  // Hands a returned scan back for reuse as the next frame's storage (avoids allocating and zeroing
  // W·H·fields values per frame). Scans of another shape are ignored.
  void recycle(OusterLidarScan&& scan);

  const OusterBatcherStats& stats() const { return stats_; }
  const OusterPacketFormat& format() const { return format_; }
  int columns_per_frame() const { return width_; }

 private:
  void start_frame(const OusterPacketHeader& header);
  OusterLidarScan finish_frame();
  OusterLidarScan take_spare();
  void add_columns(std::span<const std::byte> packet);

  OusterPacketFormat format_;
  int width_;
  std::vector<OusterField> field_names_;
  std::vector<const OusterFieldLayout*> layouts_;
  OusterLidarScan scan_;
  std::optional<OusterLidarScan> spare_;
  bool in_progress_ = false;
  std::uint32_t frame_id_mask_ = 0xFFFF;
  OusterBatcherStats stats_;
};

}  // namespace cairn::drivers
