#include "cairn/drivers/xsens/xsens_mtdata2_decoder.h"

#include "xsens_be_bytes.h"

namespace cairn::drivers {
namespace {

using namespace xsens_detail;  // NOLINT(google-build-using-namespace): BE readers only

enum class PacketResult : std::uint8_t { kDecoded, kUnknown, kBadSize, kDuplicate };

double read_real(std::span<const std::byte> b, std::size_t off, XsensPrecision precision) {
  switch (precision) {
    case XsensPrecision::kFloat32: return static_cast<double>(read_f32be(b, off));
    case XsensPrecision::kFp1220: return read_fp1220(b, off);
    case XsensPrecision::kFp1632: return read_fp1632(b, off);
    case XsensPrecision::kFloat64: return read_f64be(b, off);
  }
  return 0.0;
}

// Fills an N-value floating-point field. PositionEcef is float/double only (§3.5).
template <std::size_t N>
PacketResult real_field(std::optional<XsensReal<N>>& field, std::uint16_t xdi, std::span<const std::byte> value,
                        bool float_only = false) {
  const XsensPrecision precision = xsens_precision(xdi);
  if (float_only && (precision == XsensPrecision::kFp1220 || precision == XsensPrecision::kFp1632)) {
    return PacketResult::kBadSize;
  }
  const std::size_t width = xsens_value_size(precision);
  if (value.size() != N * width) return PacketResult::kBadSize;
  const bool duplicate = field.has_value();
  XsensReal<N>& out = field.emplace();
  out.xdi = xdi;
  for (std::size_t i = 0; i < N; ++i) out.values[i] = read_real(value, i * width, precision);
  return duplicate ? PacketResult::kDuplicate : PacketResult::kDecoded;
}

template <typename T, typename Read>
PacketResult fixed_field(std::optional<T>& field, std::span<const std::byte> value, std::size_t size, Read read) {
  if (value.size() != size) return PacketResult::kBadSize;
  const bool duplicate = field.has_value();
  field = read(value);
  return duplicate ? PacketResult::kDuplicate : PacketResult::kDecoded;
}

XsensUtcTime read_utc_time(std::span<const std::byte> v) {
  XsensUtcTime t;
  t.nanoseconds = read_u32be(v, 0);
  t.year = read_u16be(v, 4);
  t.month = read_u8(v, 6);
  t.day = read_u8(v, 7);
  t.hour = read_u8(v, 8);
  t.minute = read_u8(v, 9);
  t.second = read_u8(v, 10);
  t.flags = read_u8(v, 11);
  return t;
}

XsensGnssPvt read_gnss_pvt(std::span<const std::byte> v) {
  XsensGnssPvt p;
  p.itow_ms = read_u32be(v, 0);
  p.year = read_u16be(v, 4);
  p.month = read_u8(v, 6);
  p.day = read_u8(v, 7);
  p.hour = read_u8(v, 8);
  p.minute = read_u8(v, 9);
  p.second = read_u8(v, 10);
  p.valid = read_u8(v, 11);
  p.time_accuracy_ns = read_u32be(v, 12);
  p.nano_ns = read_i32be(v, 16);
  p.fix_type = read_u8(v, 20);
  p.flags = read_u8(v, 21);
  p.num_sv = read_u8(v, 22);
  p.reserved1 = read_u8(v, 23);
  p.lon_1e7_deg = read_i32be(v, 24);
  p.lat_1e7_deg = read_i32be(v, 28);
  p.height_mm = read_i32be(v, 32);
  p.height_msl_mm = read_i32be(v, 36);
  p.horizontal_accuracy_mm = read_u32be(v, 40);
  p.vertical_accuracy_mm = read_u32be(v, 44);
  p.vel_n_mm_s = read_i32be(v, 48);
  p.vel_e_mm_s = read_i32be(v, 52);
  p.vel_d_mm_s = read_i32be(v, 56);
  p.ground_speed_mm_s = read_i32be(v, 60);
  p.heading_of_motion_1e5_deg = read_i32be(v, 64);
  p.speed_accuracy_mm_s = read_u32be(v, 68);
  p.heading_accuracy_1e5_deg = read_u32be(v, 72);
  p.heading_of_vehicle_1e5_deg = read_i32be(v, 76);
  p.gdop = read_u16be(v, 80);
  p.pdop = read_u16be(v, 82);
  p.tdop = read_u16be(v, 84);
  p.vdop = read_u16be(v, 86);
  p.hdop = read_u16be(v, 88);
  p.ndop = read_u16be(v, 90);
  p.edop = read_u16be(v, 92);
  return p;
}

PacketResult sat_info_field(std::optional<XsensGnssSatInfo>& field, std::span<const std::byte> v) {
  if (v.size() < 8 || (v.size() - 8) % 4 != 0) return PacketResult::kBadSize;
  const std::size_t n = (v.size() - 8) / 4;
  if (n > XsensGnssSatInfo::kMaxSatellites) return PacketResult::kBadSize;
  const bool duplicate = field.has_value();
  XsensGnssSatInfo& s = field.emplace();
  s.itow_ms = read_u32be(v, 0);
  s.num_svs = read_u8(v, 4);
  for (std::size_t i = 0; i < 3; ++i) s.reserved[i] = read_u8(v, 5 + i);
  s.satellite_count = n;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t o = 8 + 4 * i;
    s.satellites[i] = XsensGnssSatellite{read_u8(v, o), read_u8(v, o + 1), read_u8(v, o + 2), read_u8(v, o + 3)};
  }
  return duplicate ? PacketResult::kDuplicate : PacketResult::kDecoded;
}

XsensRawAccGyrMagTemp read_raw(std::span<const std::byte> v) {
  XsensRawAccGyrMagTemp r;
  for (std::size_t i = 0; i < 9; ++i) r.values[i] = read_u16be(v, 2 * i);
  r.temperature = read_i16be(v, 18);
  return r;
}

PacketResult decode_packet(std::uint16_t xdi, std::span<const std::byte> v, XsensMtData2& m) {
  const auto u16 = [](std::span<const std::byte> b) { return read_u16be(b, 0); };
  const auto u32 = [](std::span<const std::byte> b) { return read_u32be(b, 0); };
  switch (static_cast<XsensDataId>(xsens_data_type(xdi))) {
    case XsensDataId::kTemperature: return real_field(m.temperature, xdi, v);
    case XsensDataId::kUtcTime: return fixed_field(m.utc_time, v, 12, read_utc_time);
    case XsensDataId::kPacketCounter: return fixed_field(m.packet_counter, v, 2, u16);
    case XsensDataId::kItow: return fixed_field(m.itow, v, 4, u32);
    case XsensDataId::kSampleTimeFine: return fixed_field(m.sample_time_fine, v, 4, u32);
    case XsensDataId::kSampleTimeCoarse: return fixed_field(m.sample_time_coarse, v, 4, u32);
    case XsensDataId::kQuaternion: return real_field(m.quaternion, xdi, v);
    case XsensDataId::kRotationMatrix: return real_field(m.rotation_matrix, xdi, v);
    case XsensDataId::kEulerAngles: return real_field(m.euler_angles, xdi, v);
    case XsensDataId::kBaroPressure: return fixed_field(m.baro_pressure, v, 4, u32);
    case XsensDataId::kDeltaV: return real_field(m.delta_v, xdi, v);
    case XsensDataId::kAcceleration: return real_field(m.acceleration, xdi, v);
    case XsensDataId::kFreeAcceleration: return real_field(m.free_acceleration, xdi, v);
    case XsensDataId::kAccelerationHr: return real_field(m.acceleration_hr, xdi, v);
    case XsensDataId::kAltitudeEllipsoid: return real_field(m.altitude_ellipsoid, xdi, v);
    case XsensDataId::kPositionEcef: return real_field(m.position_ecef, xdi, v, /*float_only=*/true);
    case XsensDataId::kLatLon: return real_field(m.lat_lon, xdi, v);
    case XsensDataId::kGnssPvtData: return fixed_field(m.gnss_pvt_data, v, kXsensGnssPvtBytes, read_gnss_pvt);
    case XsensDataId::kGnssSatInfo: return sat_info_field(m.gnss_sat_info, v);
    case XsensDataId::kRateOfTurn: return real_field(m.rate_of_turn, xdi, v);
    case XsensDataId::kDeltaQ: return real_field(m.delta_q, xdi, v);
    case XsensDataId::kRateOfTurnHr: return real_field(m.rate_of_turn_hr, xdi, v);
    case XsensDataId::kRawAccGyrMagTemp: return fixed_field(m.raw_acc_gyr_mag_temp, v, 20, read_raw);
    case XsensDataId::kMagneticField: return real_field(m.magnetic_field, xdi, v);
    case XsensDataId::kVelocityXyz: return real_field(m.velocity_xyz, xdi, v);
    case XsensDataId::kStatusByte:
      return fixed_field(m.status_byte, v, 1, [](std::span<const std::byte> b) { return read_u8(b, 0); });
    case XsensDataId::kStatusWord: return fixed_field(m.status_word, v, 4, u32);
  }
  return PacketResult::kUnknown;
}

}  // namespace

XsensMtData2Report decode_xsens_mtdata2(std::span<const std::byte> payload, XsensMtData2& out) {
  out = XsensMtData2{};
  XsensMtData2Report report;
  std::size_t off = 0;
  while (off < payload.size()) {
    if (payload.size() - off < 3) {
      report.truncated = true;
      report.truncated_at = off;
      break;
    }
    const std::uint16_t xdi = read_u16be(payload, off);
    const std::size_t size = read_u8(payload, off + 2);
    if (payload.size() - off - 3 < size) {
      report.truncated = true;
      report.truncated_at = off;
      break;
    }
    const PacketResult r = decode_packet(xdi, payload.subspan(off + 3, size), out);
    switch (r) {
      case PacketResult::kUnknown:
        if (report.unknown_packets++ == 0) report.first_unknown_xdi = xdi;
        break;
      case PacketResult::kBadSize:
        if (report.bad_size_packets++ == 0) report.first_bad_size_xdi = xdi;
        break;
      case PacketResult::kDuplicate:
        ++report.duplicate_packets;
        [[fallthrough]];
      case PacketResult::kDecoded:
        if (out.packet_count < XsensMtData2::kMaxOrder) out.order[out.packet_count] = xdi;
        ++out.packet_count;
        break;
    }
    off += 3 + size;
  }
  return report;
}

void XsensMtData2Counters::add(const XsensMtData2Report& report) {
  ++messages;
  if (report.truncated) ++truncated_messages;
  unknown_packets += report.unknown_packets;
  bad_size_packets += report.bad_size_packets;
  duplicate_packets += report.duplicate_packets;
}

}  // namespace cairn::drivers
