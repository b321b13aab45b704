// Golden test on real bytes: the ARS548 detection list in nebula-decoder-ground-truth/continental_radar
// (a rosbag2 of nebula_msgs/NebulaPackets, read through the sqlite3 CLI) must decode to nebula's
// reference detections (1708578204_202447652_detection.yaml, 308 detections) field for field.
// Tolerance: the YAML prints floats with 6 significant digits, so every float must equal the
// reference after rounding to 6 significant digits (|ours − ref| ≤ 0.5 units of the 6th digit);
// integers and flags exactly.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cairn/drivers/radar/continental_ars548.h"
#include "cairn/drivers/radar/continental_ars548_layout.h"
#include "cairn/drivers/radar/radar_point_cloud.h"
#include "radar_nebula_bag.h"

namespace cairn::drivers {
namespace {

using namespace radar_test;

const std::string kDir = std::string(CAIRN_SHARED_DATA_DIR) + "/nebula-decoder-ground-truth/continental_radar/ars548/";

TEST(ContinentalArs548, DetectionListMatchesNebulaReferenceFieldForField) {
  const std::string bag = kDir + "1708578204/1708578204.db3";
  const std::string ref_path = kDir + "1708578204_202447652_detection.yaml";
  if (!file_exists(bag) || !file_exists(ref_path)) GTEST_SKIP() << "missing " << bag;
  if (!have_sqlite3_cli()) GTEST_SKIP() << "sqlite3 command-line tool not installed";
  const auto packets = read_bag_packets(bag);
  ASSERT_EQ(packets.size(), 2U);
  const ReferenceList ref = read_reference(ref_path);
  ASSERT_EQ(ref.detections.size(), 308U);

  Ars548PacketKind kind0, kind1;
  EXPECT_EQ(classify_continental_ars548_packet(packets[0], kind0), Ars548Status::kOk);
  EXPECT_EQ(kind0, Ars548PacketKind::kObjectList);
  ASSERT_EQ(classify_continental_ars548_packet(packets[1], kind1), Ars548Status::kOk);
  ASSERT_EQ(kind1, Ars548PacketKind::kDetectionList);

  Ars548DetectionList list;
  ASSERT_EQ(decode_continental_ars548_detection_list(packets[1], list), Ars548Status::kOk);
  EXPECT_EQ(std::to_string(list.timestamp_sync_status), ref.top.at("stamp_sync_status"));
  EXPECT_TRUE(equals_printed("origin x", list.origin_x_m, ref.top.at("origin_pos.x")));
  EXPECT_TRUE(equals_printed("origin y", list.origin_y_m, ref.top.at("origin_pos.y")));
  EXPECT_TRUE(equals_printed("origin z", list.origin_z_m, ref.top.at("origin_pos.z")));
  EXPECT_TRUE(equals_printed("origin pitch", list.origin_pitch_rad, ref.top.at("origin_pitch")));
  EXPECT_TRUE(equals_printed("origin pitch std", list.origin_pitch_std_rad, ref.top.at("origin_pitch_std")));
  EXPECT_TRUE(equals_printed("origin yaw", list.origin_yaw_rad, ref.top.at("origin_yaw")));
  EXPECT_TRUE(equals_printed("origin yaw std", list.origin_yaw_std_rad, ref.top.at("origin_yaw_std")));
  EXPECT_TRUE(equals_printed("vel min", list.radial_velocity_domain_min_m_s, ref.top.at("ambiguity_free_velocity_min")));
  EXPECT_TRUE(equals_printed("vel max", list.radial_velocity_domain_max_m_s, ref.top.at("ambiguity_free_velocity_max")));
  EXPECT_TRUE(equals_printed("align az", list.alignment_azimuth_correction_rad, ref.top.at("alignment_azimuth_correction")));
  EXPECT_TRUE(equals_printed("align el", list.alignment_elevation_correction_rad, ref.top.at("alignment_elevation_correction")));
  EXPECT_EQ(std::to_string(list.alignment_status), ref.top.at("alignment_status"));

  ASSERT_EQ(list.detections.size(), ref.detections.size());
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < list.detections.size(); ++i) {
    const Ars548Detection& d = list.detections[i];
    const auto& r = ref.detections[i];
    SCOPED_TRACE("detection " + std::to_string(i));
    auto flag = [&](const char* key, int bit) {
      const bool ours = (d.invalid_flags & (1 << bit)) != 0;
      if ((ours ? "true" : "false") != r.at(key)) ++mismatches;
      EXPECT_EQ(ours ? "true" : "false", r.at(key)) << key;
    };
    flag("invalid_distance", 0); flag("invalid_distance_std", 1); flag("invalid_azimuth", 2); flag("invalid_azimuth_std", 3);
    flag("invalid_elevation", 4); flag("invalid_elevation_std", 5); flag("invalid_range_rate", 6); flag("invalid_range_rate_std", 7);
    EXPECT_TRUE(equals_printed("azimuth_angle", d.azimuth_angle_rad, r.at("azimuth_angle")));
    EXPECT_TRUE(equals_printed("azimuth_angle_std", d.azimuth_angle_std_rad, r.at("azimuth_angle_std")));
    EXPECT_TRUE(equals_printed("elevation_angle", d.elevation_angle_rad, r.at("elevation_angle")));
    EXPECT_TRUE(equals_printed("elevation_angle_std", d.elevation_angle_std_rad, r.at("elevation_angle_std")));
    EXPECT_TRUE(equals_printed("range", d.range_m, r.at("range")));
    EXPECT_TRUE(equals_printed("range_std", d.range_std_m, r.at("range_std")));
    EXPECT_TRUE(equals_printed("range_rate", d.range_rate_m_s, r.at("range_rate")));
    EXPECT_TRUE(equals_printed("range_rate_std", d.range_rate_std_m_s, r.at("range_rate_std")));
    EXPECT_EQ(std::to_string(d.rcs_dbsm), r.at("rcs"));
    EXPECT_EQ(std::to_string(d.measurement_id), r.at("measurement_id"));
    EXPECT_EQ(std::to_string(d.positive_predictive_value), r.at("raw_positive_predictive_value"));
    EXPECT_EQ(std::to_string(d.classification), r.at("classification"));
    EXPECT_EQ(std::to_string(d.multi_target_probability), r.at("raw_multi_target_probability"));
    EXPECT_EQ(std::to_string(d.object_id), r.at("object_id"));
    EXPECT_EQ(std::to_string(d.ambiguity_flag), r.at("raw_ambiguity_flag"));
  }
  EXPECT_EQ(mismatches, 0U);

  // The same detections as a point cloud: one point each (none flagged invalid here), range kept.
  RadarDetections dets;
  continental_ars548_to_radar_detections(list, Time::from_ns(1), dets);
  ASSERT_EQ(dets.detections.size(), 308U);
  for (std::size_t i = 0; i < dets.detections.size(); ++i) {
    EXPECT_NEAR(dets.detections[i].position_m.norm(), list.detections[i].range_m, 1e-4F * list.detections[i].range_m + 1e-5F);
    EXPECT_EQ(dets.detections[i].doppler_m_s, list.detections[i].range_rate_m_s);
  }
  PointCloud cloud;
  radar_detections_to_point_cloud(dets, "radar_front", cloud);
  EXPECT_EQ(cloud.size(), 308U);
  EXPECT_EQ(cloud.intensities()[0], static_cast<float>(list.detections[0].rcs_dbsm));
}

TEST(ContinentalArs548, RejectsWrongServiceMethodAndLength) {
  std::vector<std::byte> p(ars548_layout::kDetectionListBytes, std::byte{0});
  p[2] = std::byte{0x01};
  p[3] = std::byte{0x50};  // method 336
  p[4] = std::byte{0x00};
  p[5] = std::byte{0x00};
  p[6] = std::byte{0x8A};
  p[7] = std::byte{0x00};  // 35328
  Ars548DetectionList list;
  EXPECT_EQ(decode_continental_ars548_detection_list(p, list), Ars548Status::kOk);
  EXPECT_TRUE(list.detections.empty());
  auto bad = p;
  bad[0] = std::byte{1};
  EXPECT_EQ(decode_continental_ars548_detection_list(bad, list), Ars548Status::kBadServiceId);
  bad = p;
  bad[3] = std::byte{0x51};
  EXPECT_EQ(decode_continental_ars548_detection_list(bad, list), Ars548Status::kUnknownMethod);
  bad = p;
  bad.pop_back();
  EXPECT_EQ(decode_continental_ars548_detection_list(bad, list), Ars548Status::kBadLength);
  bad = p;
  bad[7] = std::byte{0x01};
  EXPECT_EQ(decode_continental_ars548_detection_list(bad, list), Ars548Status::kBadLength);
  bad = p;
  bad[ars548_layout::kNumberOfDetections + 2] = std::byte{0x03};
  bad[ars548_layout::kNumberOfDetections + 3] = std::byte{0x21};  // 801
  EXPECT_EQ(decode_continental_ars548_detection_list(bad, list), Ars548Status::kTooManyDetections);
  EXPECT_EQ(decode_continental_ars548_detection_list(std::span<const std::byte>(p.data(), 4), list), Ars548Status::kShortPacket);
}

}  // namespace
}  // namespace cairn::drivers
