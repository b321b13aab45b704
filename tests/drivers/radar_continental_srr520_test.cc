// Golden test on real bytes: the SRR520 near and HRR detection lists in
// nebula-decoder-ground-truth/continental_radar/srr520 must decode to nebula's reference YAML
// (1708578209_45566935_near_detection.yaml: 194 detections, …_76111685_hrr_detection.yaml: 32).
// Each recorded NebulaPacket holds one CAN-FD frame as [u32 CAN id, big-endian][payload] (found in the
// bag; nebula's current decoder expects the id in a separate 2-byte packet). Tolerance: floats equal the
// reference after rounding to the 6 significant digits it was printed with; integers exactly.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cairn/drivers/radar/continental_srr520.h"
#include "cairn/drivers/radar/radar_point_cloud.h"
#include "radar_nebula_bag.h"

namespace cairn::drivers {
namespace {

using namespace radar_test;

const std::string kDir = std::string(CAIRN_SHARED_DATA_DIR) + "/nebula-decoder-ground-truth/continental_radar/srr520/";

std::uint32_t u32be(const std::vector<std::byte>& b, std::size_t off) {
  return (static_cast<std::uint32_t>(b.at(off)) << 24) | (static_cast<std::uint32_t>(b.at(off + 1)) << 16) |
         (static_cast<std::uint32_t>(b.at(off + 2)) << 8) | static_cast<std::uint32_t>(b.at(off + 3));
}

void expect_matches(const Srr520DetectionList& l, const ReferenceList& ref) {
  EXPECT_EQ(std::to_string(l.global_time_ns), ref.top.at("header.stamp.nanosec"));
  EXPECT_EQ(std::to_string(l.global_time_s), ref.top.at("header.stamp.sec"));
  EXPECT_EQ(std::to_string(l.internal_time_stamp_us), ref.top.at("internal_time_stamp_usec"));
  EXPECT_EQ(std::to_string(l.global_time_sync_status), ref.top.at("global_time_stamp_sync_status"));
  EXPECT_EQ(std::to_string(l.signal_status), ref.top.at("signal_status"));
  EXPECT_EQ(std::to_string(l.sequence_counter), ref.top.at("sequence_counter"));
  EXPECT_EQ(std::to_string(l.cycle_counter), ref.top.at("cycle_counter"));
  EXPECT_TRUE(equals_printed("v_ambiguous", l.v_ambiguous_m_s, ref.top.at("v_ambiguous")));
  EXPECT_TRUE(equals_printed("max_range", l.max_range_m, ref.top.at("max_range")));
  ASSERT_EQ(l.detections.size(), ref.detections.size());
  for (std::size_t i = 0; i < l.detections.size(); ++i) {
    SCOPED_TRACE("detection " + std::to_string(i));
    const Srr520Detection& d = l.detections[i];
    const auto& r = ref.detections[i];
    EXPECT_TRUE(equals_printed("range", d.range_m, r.at("range")));
    EXPECT_TRUE(equals_printed("azimuth_angle", d.azimuth_angle_rad, r.at("azimuth_angle")));
    EXPECT_TRUE(equals_printed("range_rate", d.range_rate_m_s, r.at("range_rate")));
    EXPECT_TRUE(equals_printed("rcs", d.rcs_dbsm, r.at("rcs")));
    EXPECT_TRUE(equals_printed("snr", d.snr_db, r.at("snr")));
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(std::to_string(d.pdh_percent[k]), r.at("pdh0" + std::to_string(k)));
    }
    EXPECT_EQ(r.at("pdh05"), "0");  // not transmitted by this layout
  }
}

TEST(ContinentalSrr520, NearAndHrrDetectionListsMatchNebulaReference) {
  const std::string bag = kDir + "1708578209/1708578209.db3";
  const std::string near_ref = kDir + "1708578209_45566935_near_detection.yaml";
  const std::string hrr_ref = kDir + "1708578209_76111685_hrr_detection.yaml";
  if (!file_exists(bag) || !file_exists(near_ref) || !file_exists(hrr_ref)) GTEST_SKIP() << "missing " << bag;
  if (!have_sqlite3_cli()) GTEST_SKIP() << "sqlite3 command-line tool not installed";
  const auto packets = read_bag_packets(bag);
  ASSERT_GT(packets.size(), 50U);
  Srr520DetectionAssembler assembler;
  std::vector<Srr520DetectionList> lists;
  for (const auto& p : packets) {
    ASSERT_GE(p.size(), 4U);
    const auto* l = assembler.push(u32be(p, 0), std::span<const std::byte>(p).subspan(4));
    if (l != nullptr) lists.push_back(*l);
  }
  ASSERT_EQ(lists.size(), 2U);
  EXPECT_EQ(assembler.counters().short_frames, 0U);
  EXPECT_EQ(assembler.counters().orphan_elements, 0U);
  EXPECT_EQ(assembler.counters().unused_elements, (50U - 20U) + (20U - 4U));  // 194 = 20 frames, 32 = 4 frames
  EXPECT_EQ(assembler.counters().incomplete_lists, 0U);
  EXPECT_EQ(assembler.counters().counter_mismatches, 0U);
  EXPECT_GT(assembler.counters().ignored_frames, 0U);  // object list and status frames
  ASSERT_TRUE(lists[0].near);
  ASSERT_FALSE(lists[1].near);
  const ReferenceList near = read_reference(near_ref);
  const ReferenceList hrr = read_reference(hrr_ref);
  EXPECT_EQ(near.detections.size(), 194U);
  EXPECT_EQ(hrr.detections.size(), 32U);
  {
    SCOPED_TRACE("near");
    expect_matches(lists[0], near);
  }
  {
    SCOPED_TRACE("hrr");
    expect_matches(lists[1], hrr);
  }
  RadarDetections dets;
  continental_srr520_to_radar_detections(lists[0], Time(), dets);
  ASSERT_EQ(dets.detections.size(), 194U);
  EXPECT_NEAR(dets.detections[0].position_m.head<2>().norm(), lists[0].detections[0].range_m, 1e-5);
  PointCloud cloud;
  radar_detections_to_point_cloud(dets, "srr", cloud);
  EXPECT_EQ(cloud.intensities()[0], lists[0].detections[0].snr_db);
}

TEST(ContinentalSrr520, DecodesEachBitFieldOfAHandBuiltFragment) {
  // range raw 0xABC, azimuth raw 0x155, range rate raw 0x2AA, rcs raw 0x55, pdh00 1, pdh01..04 1010, snr 0x9.
  // bits: 101010111100 101010101 01010101010 1010101 1 1010 1001
  const std::uint64_t bits = (0xABCULL << 36) | (0x155ULL << 27) | (0x2AAULL << 16) | (0x55ULL << 9) | (1ULL << 8) |
                             (0xAULL << 4) | 0x9ULL;
  std::array<std::byte, 6> f{};
  for (std::size_t i = 0; i < 6; ++i) f[i] = static_cast<std::byte>((bits >> (8 * (5 - i))) & 0xFF);
  const Srr520Detection d = decode_srr520_fragment(f);
  EXPECT_FLOAT_EQ(d.range_m, static_cast<float>(0.024420024 * 0xABC));
  EXPECT_FLOAT_EQ(d.azimuth_angle_rad, static_cast<float>(0.006159986 * 0x155 - 1.570796327));
  EXPECT_FLOAT_EQ(d.range_rate_m_s, static_cast<float>(0.014662757 * 0x2AA - 15.0));
  EXPECT_FLOAT_EQ(d.rcs_dbsm, static_cast<float>(0.476190476 * 0x55 - 40.0));
  EXPECT_EQ(d.pdh_percent, (std::array<std::uint8_t, 5>{100, 100, 0, 100, 0}));
  EXPECT_FLOAT_EQ(d.snr_db, static_cast<float>(1.7 * 9 + 11.0));
}

TEST(ContinentalSrr520, CountsOrphanShortAndOversizedFrames) {
  Srr520DetectionAssembler a;
  std::vector<std::byte> element(64, std::byte{0});
  EXPECT_EQ(a.push(kSrr520NearElementId, element), nullptr);
  EXPECT_EQ(a.counters().orphan_elements, 1U);
  std::vector<std::byte> header(28, std::byte{0});
  header[23] = std::byte{0x01};
  header[24] = std::byte{0xF5};  // 501 detections > 500
  EXPECT_EQ(a.push(kSrr520NearHeaderId, header), nullptr);
  EXPECT_EQ(a.counters().too_many_detections, 1U);
  EXPECT_EQ(a.push(kSrr520NearHeaderId, std::span<const std::byte>(header).first(20)), nullptr);
  EXPECT_EQ(a.counters().short_frames, 1U);
  header[23] = std::byte{0x00};
  header[24] = std::byte{12};  // 12 detections: two element frames
  header[14] = std::byte{7};   // sequence counter
  EXPECT_EQ(a.push(kSrr520NearHeaderId, header), nullptr);
  element[62] = std::byte{0};
  element[63] = std::byte{7};
  EXPECT_EQ(a.push(kSrr520NearElementId, element), nullptr);
  element[62] = std::byte{1};
  const auto* l = a.push(kSrr520NearElementId, element);
  ASSERT_NE(l, nullptr);
  EXPECT_EQ(l->detections.size(), 12U);
  EXPECT_EQ(a.push(kSrr520NearElementId, element), nullptr);
  EXPECT_EQ(a.counters().unused_elements, 1U);
  EXPECT_EQ(a.push(kSrr520HrrElementId, element), nullptr);
  EXPECT_EQ(a.counters().orphan_elements, 2U);
  EXPECT_EQ(a.push(700, element), nullptr);
  EXPECT_EQ(a.counters().ignored_frames, 1U);
  EXPECT_EQ(a.counters().lists, 1U);
}

}  // namespace
}  // namespace cairn::drivers
