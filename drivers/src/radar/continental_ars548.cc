#include "cairn/drivers/radar/continental_ars548.h"

#include <cmath>
#include <limits>
#include <variant>

#include "cairn/drivers/radar/continental_ars548_layout.h"
#include "radar_bytes.h"

namespace cairn::drivers {

using namespace radar_detail;
namespace L = ars548_layout;

namespace {

using Member = std::variant<float Ars548Detection::*, std::uint8_t Ars548Detection::*, std::int8_t Ars548Detection::*,
                            std::uint16_t Ars548Detection::*>;

// Destination of each L::kDetectionFields entry, same order.
const Member kBindings[] = {
    &Ars548Detection::azimuth_angle_rad,   &Ars548Detection::azimuth_angle_std_rad,
    &Ars548Detection::invalid_flags,       &Ars548Detection::elevation_angle_rad,
    &Ars548Detection::elevation_angle_std_rad, &Ars548Detection::range_m,
    &Ars548Detection::range_std_m,         &Ars548Detection::range_rate_m_s,
    &Ars548Detection::range_rate_std_m_s,  &Ars548Detection::rcs_dbsm,
    &Ars548Detection::measurement_id,      &Ars548Detection::positive_predictive_value,
    &Ars548Detection::classification,      &Ars548Detection::multi_target_probability,
    &Ars548Detection::object_id,           &Ars548Detection::ambiguity_flag,
    &Ars548Detection::sort_index,
};
static_assert(std::size(kBindings) == std::size(L::kDetectionFields));

void decode_slot(std::span<const std::byte> slot, Ars548Detection& d) {
  for (std::size_t i = 0; i < std::size(L::kDetectionFields); ++i) {
    const L::DetectionField& f = L::kDetectionFields[i];
    std::visit(
        [&](auto member) {
          using T = std::remove_reference_t<decltype(d.*member)>;
          if constexpr (std::is_same_v<T, float>) {
            d.*member = read_f32be(slot, f.offset);
          } else if constexpr (std::is_same_v<T, std::uint16_t>) {
            d.*member = read_u16be(slot, f.offset);
          } else {
            d.*member = static_cast<T>(read_u8(slot, f.offset));
          }
        },
        kBindings[i]);
  }
}

}  // namespace

const char* to_string(Ars548Status status) {
  switch (status) {
    case Ars548Status::kOk: return "ok";
    case Ars548Status::kShortPacket: return "short packet";
    case Ars548Status::kBadServiceId: return "bad service id";
    case Ars548Status::kUnknownMethod: return "unknown method id";
    case Ars548Status::kBadLength: return "bad length";
    case Ars548Status::kTooManyDetections: return "too many detections";
  }
  return "unknown";
}

Ars548Status classify_continental_ars548_packet(std::span<const std::byte> p, Ars548PacketKind& kind) {
  kind = Ars548PacketKind::kUnknown;
  if (p.size() < L::kHeaderBytes) return Ars548Status::kShortPacket;
  if (read_u16be(p, L::kServiceIdOffset) != 0) return Ars548Status::kBadServiceId;
  std::size_t expected = 0;
  switch (read_u16be(p, L::kMethodIdOffset)) {
    case L::kDetectionListMethod: kind = Ars548PacketKind::kDetectionList; expected = L::kDetectionListBytes; break;
    case L::kObjectListMethod: kind = Ars548PacketKind::kObjectList; expected = L::kObjectListBytes; break;
    case L::kSensorStatusMethod: kind = Ars548PacketKind::kSensorStatus; expected = L::kSensorStatusBytes; break;
    case L::kFilterStatusMethod: kind = Ars548PacketKind::kFilterStatus; expected = L::kFilterStatusBytes; break;
    default: return Ars548Status::kUnknownMethod;
  }
  if (p.size() != expected || read_u32be(p, L::kLengthOffset) != expected - L::kHeaderBytes) {
    kind = Ars548PacketKind::kUnknown;
    return Ars548Status::kBadLength;
  }
  return Ars548Status::kOk;
}

Ars548Status decode_continental_ars548_detection_list(std::span<const std::byte> p, Ars548DetectionList& out) {
  Ars548PacketKind kind;
  if (const Ars548Status s = classify_continental_ars548_packet(p, kind); s != Ars548Status::kOk) return s;
  if (kind != Ars548PacketKind::kDetectionList) return Ars548Status::kUnknownMethod;
  const std::uint32_t n = read_u32be(p, L::kNumberOfDetections);
  if (n > L::kMaxDetections) return Ars548Status::kTooManyDetections;

  out.e2e_crc = read_u64be(p, L::kE2eCrc);
  out.e2e_sequence_counter = read_u32be(p, L::kE2eSequence);
  out.timestamp_ns = read_u32be(p, L::kTimestampNs);
  out.timestamp_s = read_u32be(p, L::kTimestampS);
  out.timestamp_sync_status = read_u8(p, L::kSyncStatus);
  out.event_data_qualifier = read_u32be(p, L::kEventDataQualifier);
  out.extended_qualifier = read_u8(p, L::kExtendedQualifier);
  out.origin_invalid_flags = read_u16be(p, L::kOriginInvalidFlags);
  float* const origin[12] = {&out.origin_x_m,      &out.origin_x_std_m,      &out.origin_y_m,     &out.origin_y_std_m,
                             &out.origin_z_m,      &out.origin_z_std_m,      &out.origin_roll_rad, &out.origin_roll_std_rad,
                             &out.origin_pitch_rad, &out.origin_pitch_std_rad, &out.origin_yaw_rad, &out.origin_yaw_std_rad};
  for (std::size_t i = 0; i < 12; ++i) *origin[i] = read_f32be(p, L::kOriginFloats + 4 * i);
  out.list_invalid_flags = read_u8(p, L::kListInvalidFlags);
  out.radial_velocity_domain_min_m_s = read_f32be(p, L::kRadVelDomainMin);
  out.radial_velocity_domain_max_m_s = read_f32be(p, L::kRadVelDomainMax);
  out.alignment_azimuth_correction_rad = read_f32be(p, L::kAlignmentAzimuth);
  out.alignment_elevation_correction_rad = read_f32be(p, L::kAlignmentElevation);
  out.alignment_status = read_u8(p, L::kAlignmentStatus);
  out.detections.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    decode_slot(p.subspan(L::kDetections + i * L::kDetectionBytes, L::kDetectionBytes), out.detections[i]);
  }
  return Ars548Status::kOk;
}

void continental_ars548_to_radar_detections(const Ars548DetectionList& list, Time receive_time, RadarDetections& out) {
  out.receive_time = receive_time;
  out.frame_number = list.e2e_sequence_counter;
  out.detections.clear();
  out.detections.reserve(list.detections.size());
  for (const Ars548Detection& d : list.detections) {
    if (d.invalid_distance() || d.invalid_azimuth() || d.invalid_elevation()) continue;
    const float ce = std::cos(d.elevation_angle_rad);
    RadarDetection r;
    r.position_m = Eigen::Vector3f(d.range_m * ce * std::cos(d.azimuth_angle_rad), d.range_m * ce * std::sin(d.azimuth_angle_rad),
                                   d.range_m * std::sin(d.elevation_angle_rad));
    r.doppler_m_s = d.range_rate_m_s;
    r.snr_db = static_cast<float>(d.rcs_dbsm);
    r.noise_db = std::numeric_limits<float>::quiet_NaN();
    out.detections.push_back(r);
  }
}

}  // namespace cairn::drivers
