#pragma once
// One decoded MTData2 message (MID 0x36, protocols.md §3.5): every data identifier of the §3.5 table as
// an optional field. Floating-point outputs are held as double whatever their wire precision (float32,
// fixed 12.20, fixed 16.32 and float64 all convert to double exactly), next to the XDI they came with,
// so the precision and coordinate-system bits stay known. Values are as the device sent them: no unit
// or frame conversion (see xsens_imu_sample.h for that).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace cairn::drivers {

// XDI with precision and coordinate bits stripped (`xdi & 0xFFF0`), named as in protocols.md §3.5.
enum class XsensDataId : std::uint16_t {
  kTemperature = 0x0810,
  kUtcTime = 0x1010,
  kPacketCounter = 0x1020,
  kItow = 0x1030,
  kSampleTimeFine = 0x1060,
  kSampleTimeCoarse = 0x1070,
  kQuaternion = 0x2010,
  kRotationMatrix = 0x2020,
  kEulerAngles = 0x2030,
  kBaroPressure = 0x3010,
  kDeltaV = 0x4010,
  kAcceleration = 0x4020,
  kFreeAcceleration = 0x4030,
  kAccelerationHr = 0x4040,
  kAltitudeEllipsoid = 0x5020,
  kPositionEcef = 0x5030,
  kLatLon = 0x5040,
  kGnssPvtData = 0x7010,
  kGnssSatInfo = 0x7020,
  kRateOfTurn = 0x8020,
  kDeltaQ = 0x8030,
  kRateOfTurnHr = 0x8040,
  kRawAccGyrMagTemp = 0xA010,
  kMagneticField = 0xC020,
  kVelocityXyz = 0xD010,
  kStatusByte = 0xE010,
  kStatusWord = 0xE020,
};

enum class XsensPrecision : std::uint8_t { kFloat32 = 0, kFp1220 = 1, kFp1632 = 2, kFloat64 = 3 };
enum class XsensCoordinates : std::uint8_t { kEnu = 0, kNed = 1, kNwu = 2, kReserved = 3 };

inline constexpr std::uint16_t xsens_data_type(std::uint16_t xdi) { return static_cast<std::uint16_t>(xdi & 0xFFF0); }
inline constexpr XsensPrecision xsens_precision(std::uint16_t xdi) { return static_cast<XsensPrecision>(xdi & 0x3); }
inline constexpr XsensCoordinates xsens_coordinates(std::uint16_t xdi) {
  return static_cast<XsensCoordinates>((xdi >> 2) & 0x3);
}
// Bytes per value on the wire: 4, 4, 6, 8.
std::size_t xsens_value_size(XsensPrecision precision);
const char* to_string(XsensPrecision precision);
const char* to_string(XsensCoordinates coordinates);

// The protocols.md §3.5 name of a data type ("PacketCounter", "RateOfTurn", …), or nullptr when the
// XDI (after stripping precision/coordinate bits) is not in the table.
const char* xsens_data_id_name(std::uint16_t xdi);

// N floating-point values in wire order, plus the full XDI they arrived with.
template <std::size_t N>
struct XsensReal {
  std::uint16_t xdi = 0;
  std::array<double, N> values{};

  XsensPrecision precision() const { return xsens_precision(xdi); }
  XsensCoordinates coordinates() const { return xsens_coordinates(xdi); }
  double operator[](std::size_t i) const { return values[i]; }
};

struct XsensUtcTime {
  std::uint32_t nanoseconds = 0;
  std::uint16_t year = 0;
  std::uint8_t month = 0, day = 0, hour = 0, minute = 0, second = 0;
  std::uint8_t flags = 0;  // validity bits
};

// GnssPvtData (0x7010, 94 bytes): the u-blox NAV-PVT-style record the MTi-G forwards, fields in wire order.
struct XsensGnssPvt {
  std::uint32_t itow_ms = 0;
  std::uint16_t year = 0;
  std::uint8_t month = 0, day = 0, hour = 0, minute = 0, second = 0;
  std::uint8_t valid = 0;
  std::uint32_t time_accuracy_ns = 0;
  std::int32_t nano_ns = 0;
  std::uint8_t fix_type = 0, flags = 0, num_sv = 0, reserved1 = 0;
  std::int32_t lon_1e7_deg = 0, lat_1e7_deg = 0;
  std::int32_t height_mm = 0, height_msl_mm = 0;
  std::uint32_t horizontal_accuracy_mm = 0, vertical_accuracy_mm = 0;
  std::int32_t vel_n_mm_s = 0, vel_e_mm_s = 0, vel_d_mm_s = 0;
  std::int32_t ground_speed_mm_s = 0;
  std::int32_t heading_of_motion_1e5_deg = 0;
  std::uint32_t speed_accuracy_mm_s = 0;
  std::uint32_t heading_accuracy_1e5_deg = 0;
  std::int32_t heading_of_vehicle_1e5_deg = 0;
  std::uint16_t gdop = 0, pdop = 0, tdop = 0, vdop = 0, hdop = 0, ndop = 0, edop = 0;  // 0.01
};
inline constexpr std::size_t kXsensGnssPvtBytes = 94;

struct XsensGnssSatellite {
  std::uint8_t gnss_id = 0, sv_id = 0, cno_dbhz = 0, flags = 0;
};
// GnssSatInfo (0x7020, 8 + 4·n bytes). The size byte limits n to 61.
struct XsensGnssSatInfo {
  static constexpr std::size_t kMaxSatellites = 61;
  std::uint32_t itow_ms = 0;
  std::uint8_t num_svs = 0;  // as sent
  std::array<std::uint8_t, 3> reserved{};
  std::size_t satellite_count = 0;  // entries present in `satellites`
  std::array<XsensGnssSatellite, kMaxSatellites> satellites{};
};

// RawAccGyrMagTemp (0xA010, 20 bytes): acc x,y,z, gyr x,y,z, mag x,y,z as u16, then temperature i16.
struct XsensRawAccGyrMagTemp {
  std::array<std::uint16_t, 9> values{};
  std::int16_t temperature = 0;
};

struct XsensMtData2 {
  std::optional<XsensReal<1>> temperature;          // °C
  std::optional<XsensUtcTime> utc_time;
  std::optional<std::uint16_t> packet_counter;
  std::optional<std::uint32_t> itow;
  std::optional<std::uint32_t> sample_time_fine;    // 10 kHz ticks
  std::optional<std::uint32_t> sample_time_coarse;  // s
  std::optional<XsensReal<4>> quaternion;           // q0 (scalar), q1, q2, q3
  std::optional<XsensReal<9>> rotation_matrix;      // a…i in wire order
  std::optional<XsensReal<3>> euler_angles;         // roll, pitch, yaw, deg
  std::optional<std::uint32_t> baro_pressure;       // Pa
  std::optional<XsensReal<3>> delta_v;              // m/s
  std::optional<XsensReal<3>> acceleration;         // m/s², sensor frame
  std::optional<XsensReal<3>> free_acceleration;    // m/s², earth frame
  std::optional<XsensReal<3>> acceleration_hr;      // m/s²
  std::optional<XsensReal<1>> altitude_ellipsoid;   // m
  std::optional<XsensReal<3>> position_ecef;        // m
  std::optional<XsensReal<2>> lat_lon;              // deg
  std::optional<XsensGnssPvt> gnss_pvt_data;
  std::optional<XsensGnssSatInfo> gnss_sat_info;
  std::optional<XsensReal<3>> rate_of_turn;         // rad/s, sensor frame
  std::optional<XsensReal<4>> delta_q;
  std::optional<XsensReal<3>> rate_of_turn_hr;      // rad/s
  std::optional<XsensRawAccGyrMagTemp> raw_acc_gyr_mag_temp;
  std::optional<XsensReal<3>> magnetic_field;       // a.u.
  std::optional<XsensReal<3>> velocity_xyz;         // m/s
  std::optional<std::uint8_t> status_byte;
  std::optional<std::uint32_t> status_word;

  // The XDIs of the decoded packets in wire order (the first kMaxOrder; `packet_count` counts all).
  static constexpr std::size_t kMaxOrder = 40;
  std::array<std::uint16_t, kMaxOrder> order{};
  std::size_t packet_count = 0;  // decoded (known, well-sized) packets

  std::size_t order_size() const { return packet_count < kMaxOrder ? packet_count : kMaxOrder; }
};

}  // namespace cairn::drivers
