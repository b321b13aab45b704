#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "cairn/drivers/velodyne/velodyne_packet_layout.h"
#include "le_bytes.h"

namespace cairn::drivers {
namespace {

namespace L = velodyne_layout;
using velodyne_detail::read_u16le;
using velodyne_detail::read_u32le;
using velodyne_detail::read_u8;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

Error offset_error(const char* what, std::size_t offset, unsigned value) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "velodyne data packet: %s 0x%X at byte offset %zu", what, value, offset);
  return Error{buf};
}

// Azimuth step (0.01° units) per block period for each firing group (§1.6): groups are single
// blocks, or block pairs in dual mode. Corrupt steps are replaced by the neighbouring good step.
std::array<double, L::kBlocks> azimuth_steps(const std::array<std::uint16_t, L::kBlocks>& az, std::size_t stride,
                                             double max_step_centideg) {
  const std::size_t groups = L::kBlocks / stride;
  std::array<double, L::kBlocks> step{};
  std::array<bool, L::kBlocks> good{};
  for (std::size_t g = 0; g + 1 < groups; ++g) {
    const int d = (static_cast<int>(az[(g + 1) * stride]) - static_cast<int>(az[g * stride]) + L::kAzimuthUnits) %
                  L::kAzimuthUnits;
    good[g] = d <= max_step_centideg;
    step[g] = d;
  }
  // Last group has no successor in the packet: reuse the previous good step (forward fill).
  int last_good = -1;
  for (std::size_t g = 0; g < groups; ++g) {
    if (good[g]) {
      last_good = static_cast<int>(g);
    } else if (last_good >= 0) {
      step[g] = step[static_cast<std::size_t>(last_good)];
      good[g] = true;
    }
  }
  // Leading groups before the first good step: backward fill; no good step at all: 0.
  int next_good = -1;
  for (std::size_t g = groups; g-- > 0;) {
    if (good[g]) {
      next_good = static_cast<int>(g);
    } else {
      step[g] = next_good >= 0 ? step[static_cast<std::size_t>(next_good)] : 0.0;
    }
  }
  return step;
}

// cos/sin of the azimuth at every 0.01° (the packet's resolution), refined for the fractional part of an
// interpolated azimuth by the angle-addition formula with a 4th-order series of the sub-step angle
// (|error| < 1e-16): the per-point cos/sin calls dominated decode time.
class AzimuthTrigTable {
 public:
  AzimuthTrigTable() {
    for (int i = 0; i < 36000; ++i) {
      const double a = i * 0.01 * kDegToRad;
      cos_[static_cast<std::size_t>(i)] = std::cos(a);
      sin_[static_cast<std::size_t>(i)] = std::sin(a);
    }
  }
  // `centideg` in [0, 36000).
  void cos_sin(double centideg, double& c, double& s) const {
    int i = static_cast<int>(centideg);
    if (i >= 36000) i = 35999;
    const double d = (centideg - i) * (0.01 * kDegToRad);
    const double d2 = d * d;
    const double cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0));
    const double sd = d * (1.0 - d2 * (1.0 / 6.0));
    const double ci = cos_[static_cast<std::size_t>(i)];
    const double si = sin_[static_cast<std::size_t>(i)];
    c = ci * cd - si * sd;
    s = si * cd + ci * sd;
  }

 private:
  std::array<double, 36000> cos_{};
  std::array<double, 36000> sin_{};
};

const AzimuthTrigTable& azimuth_trig_table() {
  static const AzimuthTrigTable table;
  return table;
}

}  // namespace

std::int64_t velodyne_slot_time_offset_ns(const VelodyneFiringTiming& timing, bool dual_return, std::size_t block,
                                          std::size_t slot) {
  const std::int64_t firing_block = static_cast<std::int64_t>(dual_return ? block / 2 : block);
  std::int64_t in_block = 0;
  if (timing.sequences_per_block == 2) {
    const auto lasers = static_cast<std::size_t>(timing.lasers);
    in_block = static_cast<std::int64_t>(slot / lasers) * timing.sequence_period_ns +
               static_cast<std::int64_t>(slot % lasers) * timing.slot_step_ns;
  } else {
    in_block = static_cast<std::int64_t>(slot / static_cast<std::size_t>(timing.lasers_per_firing_group)) *
               timing.slot_step_ns;
  }
  return firing_block * timing.block_period_ns + in_block;
}

VelodynePacketDecoder::VelodynePacketDecoder(VelodyneCalibration calibration, VelodyneDecoderOptions options)
    : calibration_(std::move(calibration)), options_(options), timing_(calibration_.timing()) {
  trig_.reserve(calibration_.lasers.size());
  for (const VelodyneLaserCorrection& c : calibration_.lasers) {
    trig_.push_back({std::cos(c.elevation_deg * kDegToRad), std::sin(c.elevation_deg * kDegToRad),
                     c.azimuth_offset_deg * 100.0});
  }
  slot_time_in_block_ns_.resize(L::kSlotsPerBlock);
  for (std::size_t k = 0; k < L::kSlotsPerBlock; ++k) {
    slot_time_in_block_ns_[k] = velodyne_slot_time_offset_ns(timing_, false, 0, k);
  }
}

Result<VelodynePacketInfo> VelodynePacketDecoder::decode(std::span<const std::byte> packet,
                                                         VelodyneReturnSelection which,
                                                         std::vector<VelodynePoint>& out) const {
  const AzimuthTrigTable& trig_table = azimuth_trig_table();
  if (packet.size() != L::kDataPacketBytes) {
    return Error{"velodyne data packet: expected 1206 bytes, got " + std::to_string(packet.size())};
  }
  if (trig_.size() != static_cast<std::size_t>(timing_.lasers)) {
    return Error{"velodyne decoder: calibration has " + std::to_string(trig_.size()) + " lasers, model needs " +
                 std::to_string(timing_.lasers)};
  }
  std::array<std::uint16_t, L::kBlocks> az{};
  for (std::size_t b = 0; b < L::kBlocks; ++b) {
    const std::size_t flag_at = L::block_offset(b) + L::kBlockFlagOffset;
    const std::uint16_t flag = read_u16le(packet, flag_at);
    if (flag != L::kUpperBlockFlag) return offset_error("bad block flag", flag_at, flag);
    const std::size_t az_at = L::block_offset(b) + L::kBlockAzimuthOffset;
    az[b] = read_u16le(packet, az_at);
    // Early firmware occasionally reports 36000 for 360.00° (seen in the VeloView captures).
    if (az[b] == L::kAzimuthUnits) az[b] = 0;
    if (az[b] > L::kAzimuthUnits) return offset_error("azimuth out of range", az_at, az[b]);
  }
  VelodynePacketInfo info;
  info.timestamp_us_past_hour = read_u32le(packet, L::kTimestampOffset);
  if (info.timestamp_us_past_hour >= L::kMicrosecondsPerHour) {
    return offset_error("timestamp beyond one hour", L::kTimestampOffset, info.timestamp_us_past_hour);
  }
  info.return_mode = read_u8(packet, L::kReturnModeOffset);
  info.product_id = read_u8(packet, L::kProductIdOffset);
  info.block_count = L::kBlocks;
  info.first_azimuth_deg = static_cast<float>(az.front() * 0.01);
  info.last_azimuth_deg = static_cast<float>(az.back() * 0.01);

  const bool dual = info.return_mode == L::kReturnDual;
  const std::size_t stride = dual ? 2 : 1;
  const std::array<double, L::kBlocks> step =
      azimuth_steps(az, stride, options_.max_block_azimuth_step_deg * 100.0);
  const auto single_type = info.return_mode == L::kReturnLast        ? VelodyneReturnType::kLast
                           : info.return_mode == L::kReturnStrongest ? VelodyneReturnType::kStrongest
                                                                     : VelodyneReturnType::kUnknown;
  const auto lasers = static_cast<std::size_t>(timing_.lasers);
  const double block_period = static_cast<double>(timing_.block_period_ns);
  const double resolution = calibration_.distance_resolution_m;

  for (std::size_t b = 0; b < L::kBlocks; ++b) {
    const std::size_t group = b / stride;
    const std::int64_t block_time = static_cast<std::int64_t>(group) * timing_.block_period_ns;
    for (std::size_t k = 0; k < L::kSlotsPerBlock; ++k) {
      const std::size_t at = L::slot_offset(b, k);
      const std::uint16_t raw = read_u16le(packet, at);
      const std::uint8_t intensity = read_u8(packet, at + 2);
      VelodyneReturnType type = single_type;
      if (dual) {
        const std::size_t other_at = L::slot_offset(b ^ 1U, k);
        const std::uint16_t other_raw = read_u16le(packet, other_at);
        const std::uint8_t other_intensity = read_u8(packet, other_at + 2);
        const bool even = (b % 2) == 0;
        if (even) {
          if (raw == 0) {
            ++info.points_zero_range;
            continue;
          }
          // The last return is also the strongest when it is brighter than the odd-block return.
          type = (other_raw == raw || other_raw == 0 || intensity > other_intensity) ? VelodyneReturnType::kBoth
                                                                                      : VelodyneReturnType::kLast;
          if (which == VelodyneReturnSelection::kStrongest && type != VelodyneReturnType::kBoth) continue;
        } else {
          if (raw == 0 || raw == other_raw || which == VelodyneReturnSelection::kLast) continue;
          type = other_raw != 0 && other_intensity > intensity ? VelodyneReturnType::kSecondStrongest
                                                               : VelodyneReturnType::kStrongest;
          if (which == VelodyneReturnSelection::kStrongest && type != VelodyneReturnType::kStrongest) continue;
        }
      } else if (raw == 0) {
        ++info.points_zero_range;
        continue;
      }
      const std::size_t laser = k % lasers;
      const VelodyneLaserCorrection& corr = calibration_.lasers[laser];
      const double distance = raw * resolution + corr.distance_offset_m;
      if (distance <= options_.min_range_m || distance >= options_.max_range_m) {
        ++info.points_out_of_range;
        continue;
      }
      const LaserTrig& trig = trig_[laser];
      const std::int64_t t_in_block = slot_time_in_block_ns_[k];
      double az_c = az[b] + step[group] * static_cast<double>(t_in_block) / block_period - trig.azimuth_offset_centideg;
      // Within a few turns of [0, 36000): subtracting is exact where fmod is slow.
      while (az_c >= 36000.0) az_c -= 36000.0;
      while (az_c < 0.0) az_c += 36000.0;
      if (options_.quantize_azimuth_to_0_01_deg) {
        az_c = std::round(az_c);
        if (az_c >= 36000.0) az_c -= 36000.0;
      }
      double ca = 0.0;
      double sa = 0.0;
      trig_table.cos_sin(az_c, ca, sa);
      const double xy = distance * trig.cos_elevation - corr.vertical_offset_m * trig.sin_elevation;
      const double h = corr.horizontal_offset_m;
      VelodynePoint p;
      p.x = static_cast<float>(xy * ca + h * sa);
      p.y = static_cast<float>(-(xy * sa - h * ca));
      p.z = static_cast<float>(distance * trig.sin_elevation + corr.vertical_offset_m * trig.cos_elevation);
      p.distance_m = static_cast<float>(distance);
      p.azimuth_deg = static_cast<float>(az_c * 0.01);
      if (p.azimuth_deg >= 360.0F) p.azimuth_deg = 0.0F;
      p.intensity = static_cast<float>(intensity);
      p.ring = corr.ring;
      p.laser_id = static_cast<std::uint8_t>(laser);
      p.return_type = static_cast<std::uint8_t>(type);
      p.time_offset_ns = block_time + t_in_block;
      out.push_back(p);
      ++info.points_emitted;
    }
  }
  return info;
}

}  // namespace cairn::drivers
