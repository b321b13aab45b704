#pragma once
// Ouster sensor metadata (the JSON the sensor serves at /api/v1/sensor/metadata, or that the SDK
// writes next to a recording). Both layouts are accepted (protocols.md §2.4):
//  * nested (FW 2.x/3.x, SDK ≥ 0.9): objects `sensor_info`, `beam_intrinsics`, `lidar_intrinsics`,
//    `imu_intrinsics`, `lidar_data_format`, `config_params`;
//  * legacy flat (older FW / SDKs): the same keys at top level, with `data_format` instead of
//    `lidar_data_format`; a reduced form with only the beam angles and `lidar_mode` is also accepted.
// Defaults for keys a legacy file lacks: columns_per_frame from lidar_mode, pixels_per_column = number
// of beam angles, columns_per_packet 16, column_window [0, W−1], pixel_shift_by_row = round(az·W/360)
// (the staggering the beam azimuths imply), lidar_origin_to_beam_origin_mm 12.163 (gen-1 OS-1),
// lidar_to_sensor diag(−1,−1,1)+z 36.18 mm, imu_to_sensor the typical OS-1 value, profile LEGACY.
// Errors name the JSON key path (e.g. "beam_intrinsics.beam_altitude_angles[3]: expected a number").

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "cairn/core/result.h"

namespace cairn::drivers {

enum class OusterLidarProfile : std::uint8_t {
  kUnknown = 0,
  kLegacy,
  kRng19Rfl8Sig16Nir16,       // RNG19_RFL8_SIG16_NIR16, 12-byte pixel
  kRng19Rfl8Sig16Nir16Dual,   // RNG19_RFL8_SIG16_NIR16_DUAL, 16-byte pixel
  kRng15Rfl8Nir8,             // RNG15_RFL8_NIR8 (low data rate), 4-byte pixel
  kFiveWordPixel,             // FIVE_WORD_PIXEL, 20-byte pixel
  kFusaRng15Rfl8Nir8Dual,     // FUSA_RNG15_RFL8_NIR8_DUAL, 8-byte pixel, FuSa packet header
};

enum class OusterImuProfile : std::uint8_t {
  kUnknown = 0,
  kLegacy,             // 48-byte packet, g and deg/s
  kAccel32Gyro32Nmea,  // header + NMEA block + N measurements, m/s² and rad/s
};

// "RNG19_RFL8_SIG16_NIR16" → kRng19Rfl8Sig16Nir16; unknown names → kUnknown.
OusterLidarProfile ouster_lidar_profile_from_name(std::string_view name);
const char* to_string(OusterLidarProfile profile);
OusterImuProfile ouster_imu_profile_from_name(std::string_view name);

struct OusterMetadata {
  // Identity (sensor_info or flat).
  std::string prod_line;     // e.g. "OS-1-128"
  std::string prod_sn;
  std::string build_rev;     // firmware, e.g. "v2.3.0"
  std::uint32_t initialization_id = 0;  // 0 when absent; packet headers carry the same value

  // Configuration.
  std::string lidar_mode;    // "1024x10"
  int mode_fps = 10;         // from lidar_mode (or lidar_data_format.fps)
  std::string timestamp_mode;  // empty when absent
  std::uint16_t udp_port_lidar = 7502;
  std::uint16_t udp_port_imu = 7503;
  std::string udp_profile_lidar_name = "LEGACY";
  OusterLidarProfile udp_profile_lidar = OusterLidarProfile::kLegacy;
  std::string udp_profile_imu_name = "LEGACY";
  OusterImuProfile udp_profile_imu = OusterImuProfile::kLegacy;

  // Data format.
  int columns_per_frame = 0;   // W
  int columns_per_packet = 16;
  int pixels_per_column = 0;   // H
  std::array<int, 2> column_window{0, 0};  // first, last measurement id with data
  std::vector<int> pixel_shift_by_row;     // H entries, for destaggering

  // Intrinsics. Row-major 4×4; translations in mm.
  std::vector<double> beam_altitude_angles_deg;  // H, row 0 = top beam
  std::vector<double> beam_azimuth_angles_deg;   // H
  double lidar_origin_to_beam_origin_mm = 12.163;
  std::array<double, 16> beam_to_lidar_transform{};   // [3] = n, [11] = vertical beam offset
  std::array<double, 16> lidar_to_sensor_transform{};
  std::array<double, 16> imu_to_sensor_transform{};
  bool nested_layout = false;  // which layout the file used
};

// Parses metadata JSON text. Error (naming the key path) on malformed JSON, wrong types or sizes
// (angles and pixel_shift_by_row must have H entries, transforms 16 numbers), W outside 1..8192,
// H outside 1..512, or W not a multiple of columns_per_packet. An unknown udp_profile_lidar is kept as kUnknown (the packet format then
// refuses it) so that files of newer firmware still load.
Result<OusterMetadata> parse_ouster_metadata(std::string_view json_text);

// Reads and parses a file; throws std::runtime_error "<path>: <reason>" (start-up use).
OusterMetadata load_ouster_metadata(const std::filesystem::path& path);

}  // namespace cairn::drivers
