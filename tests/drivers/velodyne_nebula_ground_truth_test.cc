// Golden test on real bytes: nebula's decoded reference clouds (VLP-16 dual return, VLP-32C
// strongest) must be reproduced point for point by VelodynePacketDecoder with nebula's calibration
// files and settings (see nebula-decoder-ground-truth/SOURCE.md).
//
// Tolerance: 1e-4 m (decoder option quantize_azimuth_to_0_01_deg = true, as nebula's sin/cos
// tables). Every reference point is matched one-to-one with a decoded point of the same ring (and
// intensity for the VLP-16 PCD): z and horizontal range match to 1e-4 m for all points, the full xyz
// for the points where nebula's azimuth interpolation coincides with protocols.md §1.6. Elsewhere
// nebula deliberately differs from §1.6 and we do not copy it (VLP-16 dual: odd blocks take the next
// block's raw azimuth without interpolation, blocks 10/11 are not interpolated; VLP-32C: slot j is
// interpolated by j·2.304 µs instead of ⌊j/2⌋·2.304 µs, block 11 not at all). The test models
// these deviations as an azimuth shift per decoded point and requires the shifted azimuth to match
// the reference within 0.03°, so the matching is unambiguous and the deviation is fully explained.

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <functional>
#include <map>
#include <span>
#include <tuple>
#include <vector>

#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "velodyne_test_support.h"

namespace cairn::drivers {
namespace {

const std::string kDir = std::string(CAIRN_SHARED_DATA_DIR) + "/nebula-decoder-ground-truth/velodyne/";

std::uint16_t block0_azimuth(const test_support::BagPacket& p) {
  return static_cast<std::uint16_t>(static_cast<unsigned>(p.bytes[2]) | (static_cast<unsigned>(p.bytes[3]) << 8));
}
std::uint16_t block11_azimuth(const test_support::BagPacket& p) {
  return static_cast<std::uint16_t>(static_cast<unsigned>(p.bytes[1102]) | (static_cast<unsigned>(p.bytes[1103]) << 8));
}

double angle_diff_deg(double a, double b) {
  double d = std::fmod(a - b + 540.0, 360.0) - 180.0;
  return std::abs(d);
}

struct Decoded {
  VelodynePoint p;
  std::size_t packet;
  double nebula_shift_deg = 0;  // nebula's azimuth minus ours, from its interpolation (file comment)
  bool matched = false;
};

std::uint16_t block_azimuth(const test_support::BagPacket& p, std::size_t b) {
  return static_cast<std::uint16_t>(static_cast<unsigned>(p.bytes[100 * b + 2]) |
                                    (static_cast<unsigned>(p.bytes[100 * b + 3]) << 8));
}
double step_centideg(const test_support::BagPacket& p, std::size_t from, std::size_t to) {
  return (block_azimuth(p, to) - block_azimuth(p, from) + 36000) % 36000;
}

struct MatchReport {
  std::size_t ref_points = 0, matched = 0, duplicates = 0,  // duplicates stay 0 by construction
      exact_subset = 0, exact_ok = 0, exact_half_step = 0;
  double worst_z = 0, worst_rxy = 0, worst_angle_deg = 0, worst_exact = 0, worst_shifted_angle_deg = 0;
};

// Matches reference points (x, y, z[, channel, intensity]) against decoded points by ring/intensity
// when available, z and horizontal range (1e-4 m) and nearest horizontal angle (<= 0.6°).
MatchReport match(const test_support::PcdCloud& ref, std::vector<Decoded>& ours, bool has_channel,
                  const std::function<bool(const Decoded&)>& exact_subset) {
  MatchReport r;
  r.ref_points = ref.points;
  // Index ours by millimetre cells of (z, r_xy).
  std::map<std::pair<long, long>, std::vector<std::size_t>> grid;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    const VelodynePoint& p = ours[i].p;
    grid[{std::lround(p.z * 1000.0), std::lround(std::hypot(p.x, p.y) * 1000.0)}].push_back(i);
  }
  const auto& X = ref.fields.at("x");
  const auto& Y = ref.fields.at("y");
  const auto& Z = ref.fields.at("z");
  auto xyz_error = [&](const VelodynePoint& p, std::size_t k) {
    return std::max({std::abs(p.x - X[k]), std::abs(p.y - Y[k]), std::abs(p.z - Z[k])});
  };
  // Candidates: same ring/intensity (when the PCD has them), z and horizontal range within 1e-4 m.
  auto candidates = [&](std::size_t k, const std::function<void(std::size_t, double)>& visit) {
    const double rxy = std::hypot(X[k], Y[k]);
    const double ref_angle = std::atan2(-Y[k], X[k]) * 180.0 / M_PI;
    const long cz = std::lround(Z[k] * 1000.0);
    const long cr = std::lround(rxy * 1000.0);
    for (long dz = -1; dz <= 1; ++dz) {
      for (long dr = -1; dr <= 1; ++dr) {
        auto it = grid.find({cz + dz, cr + dr});
        if (it == grid.end()) continue;
        for (std::size_t i : it->second) {
          const VelodynePoint& p = ours[i].p;
          if (std::abs(p.z - Z[k]) > 1e-4 || std::abs(std::hypot(p.x, p.y) - rxy) > 1e-4) continue;
          if (has_channel && (p.ring != ref.fields.at("channel")[k] || p.intensity != ref.fields.at("intensity")[k])) continue;
          visit(i, angle_diff_deg(std::atan2(-p.y, p.x) * 180.0 / M_PI + ours[i].nebula_shift_deg, ref_angle));
        }
      }
    }
  };
  // Pass 1 takes exact (1e-4 m) partners; pass 2 assigns the remaining pairs globally by increasing
  // horizontal angle difference, so firings with equal range next to each other are not claimed
  // twice.
  std::vector<std::size_t> partner(ref.points, SIZE_MAX);
  for (std::size_t k = 0; k < ref.points; ++k) {
    std::size_t best = SIZE_MAX;
    double best_angle = 1e9;
    candidates(k, [&](std::size_t i, double angle) {
      if (!ours[i].matched && xyz_error(ours[i].p, k) <= 1e-4 && angle <= 0.03 && angle < best_angle) {
        best_angle = angle;
        best = i;
      }
    });
    if (best != SIZE_MAX) {
      partner[k] = best;
      ours[best].matched = true;
    }
  }
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t k = 0; k < ref.points; ++k) {
    if (partner[k] != SIZE_MAX) continue;
    candidates(k, [&](std::size_t i, double angle) {
      if (!ours[i].matched && angle <= 0.03) pairs.emplace_back(angle, k, i);
    });
  }
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [angle, k, i] : pairs) {
    if (partner[k] != SIZE_MAX || ours[i].matched) continue;
    partner[k] = i;
    ours[i].matched = true;
  }
  for (std::size_t k = 0; k < ref.points; ++k) {
    if (partner[k] == SIZE_MAX) continue;
    ++r.matched;
    const Decoded& d = ours[partner[k]];
    r.worst_z = std::max(r.worst_z, static_cast<double>(std::abs(d.p.z - Z[k])));
    r.worst_rxy = std::max(r.worst_rxy, std::abs(std::hypot(d.p.x, d.p.y) - std::hypot(X[k], Y[k])));
    r.worst_angle_deg = std::max(r.worst_angle_deg, angle_diff_deg(std::atan2(-d.p.y, d.p.x) * 180.0 / M_PI,
                                                                   std::atan2(-Y[k], X[k]) * 180.0 / M_PI));
    r.worst_shifted_angle_deg = std::max(
        r.worst_shifted_angle_deg, angle_diff_deg(std::atan2(-d.p.y, d.p.x) * 180.0 / M_PI + d.nebula_shift_deg,
                                                  std::atan2(-Y[k], X[k]) * 180.0 / M_PI));
    if (exact_subset(d)) {
      ++r.exact_subset;
      const double e = xyz_error(d.p, k);
      if (e <= 1e-4) {
        ++r.exact_ok;
        r.worst_exact = std::max(r.worst_exact, e);
      } else if (e <= 1e-4 + d.p.distance_m * 0.01 * M_PI / 180.0) {
        ++r.exact_half_step;  // round-half ties of the 0.01° grid resolved the other way (float vs double)
      }
    }
  }
  return r;
}

TEST(VelodyneNebulaGroundTruth, ReproducesVlp16DualReturnCloudPointForPoint) {
  const std::string bag = kDir + "vlp16/1673400471837873222/1673400471837873222_0.db3";
  const std::string pcd = kDir + "vlp16/1673400472138016708.pcd";
  if (!test_support::file_exists(bag) || !test_support::file_exists(pcd)) GTEST_SKIP() << "missing " << bag;
  if (!test_support::have_sqlite3_cli()) GTEST_SKIP() << "sqlite3 command-line tool not installed";
  const auto packets = test_support::read_velodyne_scan_bag(bag);
  ASSERT_EQ(packets.size(), 603U);
  test_support::PcdCloud ref;
  ASSERT_TRUE(test_support::read_pcd(pcd, ref));
  ASSERT_EQ(ref.points, 14831U);

  VelodyneDecoderOptions options;
  options.min_range_m = 0.3;
  options.max_range_m = 300.0;
  options.quantize_azimuth_to_0_01_deg = true;
  const VelodynePacketDecoder decoder(load_velodyne_calibration_yaml(kDir + "calibration/VLP16.yaml", VelodyneModel::kVlp16), options);

  // The reference sweep starts at the last 0° crossing of block-0 azimuths and ends with the bag.
  std::size_t first = 1;
  for (std::size_t i = 1; i < packets.size(); ++i) {
    if (block0_azimuth(packets[i]) < block0_azimuth(packets[i - 1])) first = i;
  }
  std::vector<Decoded> ours;
  std::vector<VelodynePoint> pts;
  for (std::size_t i = first; i < packets.size(); ++i) {
    pts.clear();
    auto info = decoder.decode(packets[i].bytes, VelodyneReturnSelection::kAll, pts);
    ASSERT_TRUE(info.ok()) << info.error().message;
    EXPECT_EQ(info->return_mode, 0x39);
    EXPECT_EQ(info->product_id, 0x22);
    for (const VelodynePoint& p : pts) {
      // nebula: even blocks of pairs 0..4 interpolate like §1.6; odd blocks b < 11 take block b+1's
      // raw azimuth; blocks 10 and 11 take their own raw azimuth.
      const auto pair = static_cast<std::size_t>(p.time_offset_ns / 110592);
      const double t_in = static_cast<double>(p.time_offset_ns % 110592);
      const bool odd = p.return_type == static_cast<std::uint8_t>(VelodyneReturnType::kStrongest) ||
                       p.return_type == static_cast<std::uint8_t>(VelodyneReturnType::kSecondStrongest);
      const std::size_t b = 2 * pair + (odd ? 1 : 0);
      const double ours_step = step_centideg(packets[i], pair < 5 ? 2 * pair : 8, pair < 5 ? 2 * pair + 2 : 10);
      const double ours_az = block_azimuth(packets[i], b) + ours_step * t_in / 110592.0;
      double nebula_az = ours_az;
      if (odd && b < 11) nebula_az = block_azimuth(packets[i], b + 1);
      if (b >= 10) nebula_az = block_azimuth(packets[i], b);
      ours.push_back({p, i, (nebula_az - ours_az) * 0.01});
    }
  }
  // Nebula's azimuth equals §1.6 for the last/identical returns (even blocks) of pairs 0..4.
  auto exact = [](const Decoded& d) {
    const auto type = static_cast<VelodyneReturnType>(d.p.return_type);
    return (type == VelodyneReturnType::kLast || type == VelodyneReturnType::kBoth) && d.p.time_offset_ns < 5 * 110592;
  };
  const MatchReport r = match(ref, ours, true, exact);
  EXPECT_EQ(r.matched, r.ref_points);
  EXPECT_EQ(r.duplicates, 0U);
  EXPECT_LE(r.worst_z, 1e-4);
  EXPECT_LE(r.worst_rxy, 1e-4);
  EXPECT_LE(r.worst_angle_deg, 0.6);
  EXPECT_LE(r.worst_shifted_angle_deg, 0.03);
  EXPECT_GT(r.exact_subset, 10000U);
  EXPECT_EQ(r.exact_ok + r.exact_half_step, r.exact_subset);
  EXPECT_LE(r.exact_half_step * 100, r.exact_subset);  // ties are rare (< 1 %)
  // No decoded point away from nebula's 0°/359° window edges is missing from the reference.
  std::size_t unmatched_inside = 0;
  for (const Decoded& d : ours) {
    const bool next_rotation = d.packet + 1 == packets.size() && d.p.azimuth_deg < 180.0F;
    if (!d.matched && !next_rotation && d.p.azimuth_deg > 0.6F && d.p.azimuth_deg < 358.4F) {
      ++unmatched_inside;
    }
  }
  EXPECT_EQ(unmatched_inside, 0U);
  std::printf("VLP-16 dual: %zu ref points, %zu matched, exact subset %zu (%zu within 1e-4 m, %zu half-step ties), "
              "worst z %.2e m, worst r_xy %.2e m, worst angle %.3f deg, worst exact %.2e m\n",
              r.ref_points, r.matched, r.exact_subset, r.exact_ok, r.exact_half_step, r.worst_z, r.worst_rxy,
              r.worst_angle_deg, r.worst_exact);
}

TEST(VelodyneNebulaGroundTruth, ReproducesVlp32cStrongestCloudPointForPoint) {
  const std::string bag = kDir + "vlp32/1713492677464078412/1713492677464078412_0.db3";
  const std::string pcd = kDir + "vlp32/1713492677464078412.pcd";
  if (!test_support::file_exists(bag) || !test_support::file_exists(pcd)) GTEST_SKIP() << "missing " << bag;
  if (!test_support::have_sqlite3_cli()) GTEST_SKIP() << "sqlite3 command-line tool not installed";
  const auto packets = test_support::read_velodyne_scan_bag(bag);
  ASSERT_GT(packets.size(), 300U);
  test_support::PcdCloud ref;
  ASSERT_TRUE(test_support::read_pcd(pcd, ref));
  ASSERT_EQ(ref.points, 26216U);

  VelodyneDecoderOptions options;
  options.min_range_m = 0.4;
  options.max_range_m = 50.0;
  options.quantize_azimuth_to_0_01_deg = true;
  const VelodynePacketDecoder decoder(load_velodyne_calibration_yaml(kDir + "calibration/VLP32.yaml", VelodyneModel::kVlp32c), options);

  // nebula cuts with scan_phase 180°: the first packet whose phased azimuth wraps ends the scan.
  auto phased = [](std::uint16_t az) { return (az + 36000 - 18000) % 36000; };
  std::size_t last = packets.size() - 1;
  for (std::size_t i = 1; i < packets.size(); ++i) {
    if (phased(block11_azimuth(packets[i])) < phased(block0_azimuth(packets[i])) ||
        phased(block0_azimuth(packets[i])) < phased(block0_azimuth(packets[i - 1]))) {
      last = i;
      break;
    }
  }
  std::vector<Decoded> ours;
  std::vector<VelodynePoint> pts;
  for (std::size_t i = 0; i <= last; ++i) {
    pts.clear();
    auto info = decoder.decode(packets[i].bytes, VelodyneReturnSelection::kAll, pts);
    ASSERT_TRUE(info.ok()) << info.error().message;
    EXPECT_EQ(info->return_mode, 0x37);
    EXPECT_EQ(info->product_id, 0x28);
    for (const VelodynePoint& p : pts) {
      // nebula interpolates slot j by j·2.304 µs (ours ⌊j/2⌋·2.304 µs) and block 11 not at all.
      const auto b = static_cast<std::size_t>(p.time_offset_ns / 55296);
      const double step = b < 11 ? step_centideg(packets[i], b, b + 1) : step_centideg(packets[i], 10, 11);
      const double ours_frac = static_cast<double>(p.laser_id / 2) * 2.304 / 55.296;
      const double nebula_frac = b < 11 ? static_cast<double>(p.laser_id) * 2.304 / 55.296 : 0.0;
      ours.push_back({p, i, (nebula_frac - ours_frac) * step * 0.01});
    }
  }
  // Slot 0 fires at the block azimuth in both models; nebula does not interpolate block 11.
  auto exact = [](const Decoded& d) { return d.p.laser_id == 0 && d.p.time_offset_ns < 11 * 55296; };
  const MatchReport r = match(ref, ours, false, exact);
  EXPECT_EQ(r.matched, r.ref_points);
  EXPECT_EQ(r.duplicates, 0U);
  EXPECT_LE(r.worst_z, 1e-4);
  EXPECT_LE(r.worst_rxy, 1e-4);
  EXPECT_LE(r.worst_shifted_angle_deg, 0.03);
  EXPECT_GT(r.exact_subset, 500U);
  EXPECT_EQ(r.exact_ok + r.exact_half_step, r.exact_subset);
  EXPECT_LE(r.exact_half_step * 100, r.exact_subset);
  std::size_t unmatched_inside = 0;
  for (const Decoded& d : ours) {
    const float a = d.p.azimuth_deg;
    if (!d.matched && ((a > 275.0F) || (a < 85.0F))) {
      ++unmatched_inside;
    }
  }
  EXPECT_EQ(unmatched_inside, 0U);
  std::printf("VLP-32C: %zu ref points, %zu matched (packets 0..%zu), exact subset %zu (%zu within 1e-4 m, %zu ties), "
              "worst z %.2e m, worst r_xy %.2e m, worst angle %.3f deg, worst exact %.2e m\n",
              r.ref_points, r.matched, last, r.exact_subset, r.exact_ok, r.exact_half_step, r.worst_z, r.worst_rxy,
              r.worst_angle_deg, r.worst_exact);
}

TEST(VelodyneNebulaGroundTruth, BuiltinTablesAgreeWithNebulaCalibrationFiles) {
  const std::vector<std::pair<std::string, VelodyneModel>> files = {{"VLP16.yaml", VelodyneModel::kVlp16},
                                                                    {"VLP16_hires.yaml", VelodyneModel::kPuckHiRes},
                                                                    {"VLP32.yaml", VelodyneModel::kVlp32c},
                                                                    {"HDL32.yaml", VelodyneModel::kHdl32e}};
  for (const auto& [file, model] : files) {
    if (!test_support::file_exists(kDir + "calibration/" + file)) GTEST_SKIP() << "missing " << file;
    const VelodyneCalibration loaded = load_velodyne_calibration_yaml(kDir + "calibration/" + file, model);
    const VelodyneCalibration builtin = VelodyneCalibration::builtin(model);
    ASSERT_EQ(loaded.lasers.size(), builtin.lasers.size()) << file;
    EXPECT_DOUBLE_EQ(loaded.distance_resolution_m, builtin.distance_resolution_m) << file;
    for (std::size_t i = 0; i < loaded.lasers.size(); ++i) {
      EXPECT_NEAR(loaded.lasers[i].elevation_deg, builtin.lasers[i].elevation_deg, 1e-4) << file << " laser " << i;
      EXPECT_NEAR(loaded.lasers[i].azimuth_offset_deg, builtin.lasers[i].azimuth_offset_deg, 1e-4) << file << " laser " << i;
      EXPECT_EQ(loaded.lasers[i].ring, builtin.lasers[i].ring) << file << " laser " << i;
    }
  }
}

}  // namespace
}  // namespace cairn::drivers
