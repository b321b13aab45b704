#pragma once
// One line of a CARMEN 1.x text log (carmen.sourceforge.net, logger format; the Radish / Freiburg 2D
// benchmark logs), whitespace-separated tokens, first token = message name:
//
//   FLASER n r_1 .. r_n x y theta odom_x odom_y odom_theta ipc_timestamp ipc_host logger_timestamp
//   ROBOTLASER1 laser_type start_angle fov angular_resolution max_range accuracy remission_mode
//               n r_1 .. r_n m e_1 .. e_m laser_x laser_y laser_theta robot_x robot_y robot_theta
//               tv rv forward_safety_dist side_safety_dist turn_axis ipc_timestamp ipc_host logger_timestamp
//   ODOM x y theta tv rv accel ipc_timestamp ipc_host logger_timestamp
//   PARAM name value [ipc_host ipc_timestamp ...]
//   # comment
//
// Units: metres, radians, m/s, rad/s, seconds. FLASER carries no beam geometry; it is implied by n
// (CARMEN's convention): first beam at -90 degrees, spacing 1 degree for 180/181 beams, 0.5 degree
// for 360/361, 0.25 degree for 720/721; other counts spread over 180 degrees (n - 1 gaps).
// Every other message name (NEFF, SYNC, RLASER, TRUEPOS, RAWLASER*, ...) is reported as kOther with its
// name, unparsed.
//
// Pure function: no I/O. Errors read "line 12: FLASER: <what>" (1-based line number).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "cairn/core/laser_scan_2d.h"
#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"

namespace cairn::drivers {

enum class CarmenLaserFormat : std::uint8_t { kFlaser, kRobotLaser1 };

struct CarmenLaser {
  CarmenLaserFormat format = CarmenLaserFormat::kFlaser;
  LaserScan2d scan;          // stamp = ipc_timestamp; range_max_m from ROBOTLASER1 or the parse options
  Rigid2d laser_pose;        // pose of the laser in the log's world frame as written (x y theta)
  Rigid2d robot_pose;        // odometry pose of the robot base as written (odom_x odom_y odom_theta)
  double ipc_timestamp_s = 0.0;     // as written (may be relative, absolute Unix, or quantised)
  double logger_timestamp_s = 0.0;
  std::string host;
  // ROBOTLASER1 only (zero for FLASER):
  double translational_velocity_mps = 0.0;
  double rotational_velocity_radps = 0.0;
  std::size_t line_number = 0;  // 1-based line in the file
};

struct CarmenOdometry {
  Rigid2d pose;                 // x y theta in the odometry frame
  double translational_velocity_mps = 0.0;
  double rotational_velocity_radps = 0.0;
  double acceleration_mps2 = 0.0;
  Time stamp;                   // = ipc_timestamp
  double ipc_timestamp_s = 0.0;
  double logger_timestamp_s = 0.0;
  std::string host;
  std::size_t line_number = 0;
};

enum class CarmenLineKind : std::uint8_t {
  kLaser,     // FLASER or ROBOTLASER1: `laser`
  kOdometry,  // ODOM: `odometry`
  kParam,     // PARAM: `param_name`, `param_value`
  kComment,   // '#' line
  kBlank,     // empty or whitespace only
  kOther,     // any other message name: `message_name`
};

struct CarmenLine {
  CarmenLineKind kind = CarmenLineKind::kBlank;
  CarmenLaser laser;
  CarmenOdometry odometry;
  std::string param_name;
  std::string param_value;
  std::string message_name;
};

struct CarmenParseOptions {
  // FLASER has no maximum range field: readings at or above this are "no return". CARMEN's SICK
  // drivers write 81.91 m (or the PARAM robot_front_laser_max) for no return.
  float flaser_range_max_m = 80.0F;
  float range_min_m = 0.0F;         // shorter readings are invalid (both formats)
};

Result<CarmenLine> parse_carmen_line(std::string_view line, std::size_t line_number,
                                     const CarmenParseOptions& options = {});

// FLASER beam geometry implied by the beam count (see the header comment).
void flaser_beam_geometry(std::size_t beam_count, double& angle_min_rad, double& angle_increment_rad);

}  // namespace cairn::drivers
