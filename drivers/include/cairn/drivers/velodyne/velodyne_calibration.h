#pragma once
// Per-laser geometry and firing timing of the Velodyne 16/32-laser models (protocols.md §1.4, §1.10).
//
// Built-in tables: VLP-16 and Puck Hi-Res from protocols.md §1.4; VLP-32C and HDL-32E elevations and
// azimuth offsets from the ROS-style calibration files shipped with tier4/nebula (the tests compare
// the built-in tables with those files). The calibration comes from the configured profile, never
// from the packet's product byte: early VLP-16 firmware reports 0x21 (HDL-32E).
//
// Angle convention: elevation is positive upwards; `azimuth_offset_deg` is the ROS `rot_correction`
// and is subtracted from the firing azimuth. Offsets follow velodyne_pointcloud: the vertical offset
// moves the beam origin along the sensor z axis, the horizontal offset sideways (see
// velodyne_packet_decoder.h for the formula).

#include <cstdint>
#include <string>
#include <vector>

namespace cairn::drivers {

enum class VelodyneModel : std::uint8_t { kVlp16, kPuckHiRes, kVlp32c, kHdl32e };

// "VLP-16" style name, for logs and configuration.
const char* to_string(VelodyneModel model);
// Accepts "VLP16", "VLP-16", "PuckHiRes", "VLP16_hires", "VLP32C", "VLP-32C", "HDL32E", "HDL-32E"
// (case-insensitive). Throws std::invalid_argument naming the accepted forms otherwise.
VelodyneModel velodyne_model_from_string(const std::string& name);

struct VelodyneLaserCorrection {
  double elevation_deg = 0.0;          // vert_correction
  double azimuth_offset_deg = 0.0;     // rot_correction, subtracted from the firing azimuth
  double vertical_offset_m = 0.0;      // vert_offset_correction
  double horizontal_offset_m = 0.0;    // horiz_offset_correction
  double distance_offset_m = 0.0;      // dist_correction, added to every non-zero range
  std::uint16_t ring = 0;              // 0 = lowest beam
};

// Firing timing of one 100-byte block (protocols.md §1.5, §1.10). All in nanoseconds so that
// per-point offsets are exact integers.
struct VelodyneFiringTiming {
  int lasers = 16;                       // distinct lasers; slots per block are always 32
  int sequences_per_block = 2;           // VLP-16: 2 sequences of 16 lasers; 32-laser models: 1
  std::int64_t block_period_ns = 110592; // time between the first firings of consecutive blocks
  std::int64_t sequence_period_ns = 55296;
  std::int64_t slot_step_ns = 2304;      // time between consecutive firing groups
  int lasers_per_firing_group = 1;       // VLP-32C fires slots 2i and 2i+1 together
};

struct VelodyneCalibration {
  VelodyneModel model = VelodyneModel::kVlp16;
  double distance_resolution_m = 0.002;  // 2 mm, VLP-32C 4 mm
  std::vector<VelodyneLaserCorrection> lasers;  // indexed by laser id (slot mod lasers)

  static VelodyneCalibration builtin(VelodyneModel model);
  VelodyneFiringTiming timing() const;
};

// Loads a ROS velodyne_pointcloud / nebula calibration YAML (`lasers:` list with laser_id,
// vert_correction [rad], rot_correction [rad], vert_offset_correction [m], horiz_offset_correction
// [m], dist_correction [m]; optional `distance_resolution` [m]). Rings are assigned by sorting the
// elevations. The laser count must match the model. Throws std::runtime_error naming the file and
// the problem (start-up path).
VelodyneCalibration load_velodyne_calibration_yaml(const std::string& path, VelodyneModel model);

}  // namespace cairn::drivers
