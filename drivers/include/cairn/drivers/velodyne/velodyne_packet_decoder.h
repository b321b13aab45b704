#pragma once
// Pure decoder of 1206-byte Velodyne data packets (VLP-16, Puck Hi-Res, VLP-32C, HDL-32E) into
// points. No sockets, threads, logging or allocation beyond appending to the caller's vector.
//
// Frame: ROS sensor frame — x forward (the azimuth-0 direction), y left, z up, metres. With firing
// azimuth α (clockwise from forward, minus the laser's azimuth offset), elevation ω, range R,
// vertical offset v and horizontal offset h (velodyne_pointcloud model, protocols.md §1.7):
//   xy = R cos ω − v sin ω,  z = R sin ω + v cos ω
//   x  = xy cos α + h sin α, y = −(xy sin α − h cos α)
// (for v = h = 0 this is x = R cos ω cos α, y = −R cos ω sin α, z = R sin ω).
//
// Time: `time_offset_ns` is relative to the packet timestamp (first firing of block 0), per
// protocols.md §1.5 / §1.10. Azimuth: per-point linear interpolation between block azimuths, §1.6.
// Dual return (§1.3): even block = last return, odd block = strongest (or second strongest when the
// last return is also the strongest); identical distances give one point of type kBoth.
// Thread-safety: decode() is const and may be called from several threads at once.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/drivers/velodyne/velodyne_calibration.h"

namespace cairn::drivers {

enum class VelodyneReturnType : std::uint8_t {
  kUnknown = 0,
  kStrongest = 1,        // single-strongest mode, or the strongest of a dual pair
  kLast = 2,             // single-last mode, or the last of a dual pair that is not the strongest
  kBoth = 3,             // dual mode: last return that is also the strongest (or identical pair)
  kSecondStrongest = 4,  // dual mode: odd block when the last return is the strongest
};

// Which returns of a dual-return packet to emit. Single-return packets always emit every return.
enum class VelodyneReturnSelection : std::uint8_t {
  kAll,        // both returns of a dual pair (identical pairs once, as kBoth)
  kStrongest,  // one point per firing: the strongest return
  kLast,       // one point per firing: the last return
};

struct VelodynePoint {
  float x = 0, y = 0, z = 0;  // ROS sensor frame, m (see header comment)
  float distance_m = 0;       // corrected range along the beam
  float azimuth_deg = 0;      // [0, 360), direction of the point: interpolated firing azimuth − offset
  float intensity = 0;        // calibrated reflectivity byte, 0..255
  std::uint16_t ring = 0;     // 0 = lowest beam
  std::uint8_t laser_id = 0;  // calibration index (slot mod lasers)
  std::uint8_t return_type = 0;  // VelodyneReturnType
  std::int64_t time_offset_ns = 0;  // from the packet timestamp
};

struct VelodynePacketInfo {
  std::uint8_t return_mode = 0;          // byte 1204 as received (0x37/0x38/0x39)
  std::uint8_t product_id = 0;           // byte 1205 as received (may be 0x21 on old VLP-16s)
  std::uint32_t timestamp_us_past_hour = 0;
  std::uint32_t block_count = 0;         // always 12 for an accepted packet
  std::uint32_t points_emitted = 0;
  std::uint32_t points_zero_range = 0;   // firing slots with distance 0 (no return)
  std::uint32_t points_out_of_range = 0; // non-zero ranges outside [min_range_m, max_range_m]
  float first_azimuth_deg = 0;           // block 0 azimuth
  float last_azimuth_deg = 0;            // block 11 azimuth
};

struct VelodyneDecoderOptions {
  double min_range_m = 0.0;  // ranges <= this are dropped (counted as out of range); 0 keeps all
  double max_range_m = std::numeric_limits<double>::infinity();  // ranges >= this are dropped
  // Round the corrected azimuth to the 0.01° grid before x/y, as the ROS and nebula drivers do
  // (their sin/cos tables). Off by default: the interpolated azimuth is used as is.
  bool quantize_azimuth_to_0_01_deg = false;
  // A block-to-block azimuth step above this is treated as corrupt and the previous good step is
  // used instead (§1.6). 2° per block ≈ 3000 rpm for the VLP-16.
  double max_block_azimuth_step_deg = 2.0;
};

class VelodynePacketDecoder {
 public:
  explicit VelodynePacketDecoder(VelodyneCalibration calibration, VelodyneDecoderOptions options = {});

  // Decodes one data packet, appending its points to `out` (never clears it). Errors (nothing is
  // appended): size != 1206, a block flag != FF EE, an azimuth > 36000 (36000 is read as 0°, as
  // early firmware sends it) or a timestamp beyond one hour, each naming the byte offset.
  Result<VelodynePacketInfo> decode(std::span<const std::byte> packet, VelodyneReturnSelection which,
                                    std::vector<VelodynePoint>& out) const;

  const VelodyneCalibration& calibration() const { return calibration_; }
  const VelodyneDecoderOptions& options() const { return options_; }

  // Upper bound of points one packet can produce (for reserving).
  static constexpr std::size_t kMaxPointsPerPacket = 384;

 private:
  struct LaserTrig {
    double cos_elevation, sin_elevation, azimuth_offset_centideg;
  };
  VelodyneCalibration calibration_;
  VelodyneDecoderOptions options_;
  VelodyneFiringTiming timing_;
  std::vector<LaserTrig> trig_;
  std::vector<std::int64_t> slot_time_in_block_ns_;  // 32 slots
};

// Time offset of slot k of block b for a given timing and return mode (protocols.md §1.5, §1.10).
std::int64_t velodyne_slot_time_offset_ns(const VelodyneFiringTiming& timing, bool dual_return, std::size_t block,
                                          std::size_t slot);

}  // namespace cairn::drivers
