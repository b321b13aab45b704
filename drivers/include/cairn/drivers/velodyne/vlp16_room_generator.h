#pragma once
// Deterministic synthetic VLP-16 recording: a ray-cast box room with boxes and pillars, the sensor
// at a fixed or slowly moving pose, 600 rpm (configurable), single-strongest return, 753.5 data
// packets/s on the data port and one position packet per second (no NMEA, PPS absent) on the
// position port. The default demo recording until the simulator exists. No randomness.
//
// World frame: room corner at the origin, x along the length, y along the width, z up. Sensor frame:
// ROS (x forward, y left, z up), yawed by the sensor yaw about world z. Each beam is cast along the
// azimuth the decoder will reconstruct (quantized block azimuths, §1.6 interpolation) from the
// beam origin the decoder assumes (vertical offset, velodyne_pointcloud model), so decoded points
// lie on the scene surfaces up to the 2 mm range quantization. Beams that hit nothing within
// `max_range_m` (none inside a closed room) produce distance 0.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/time.h"

namespace cairn::drivers {

struct RoomBox {
  Eigen::Vector3d min_m;
  Eigen::Vector3d max_m;
};

struct RoomPillar {  // vertical cylinder from floor to ceiling
  Eigen::Vector2d center_m;
  double radius_m = 0.2;
};

struct Vlp16RoomGeneratorOptions {
  double duration_s = 10.0;                              // recording length
  double rpm = 600.0;                                    // rotation speed
  Eigen::Vector3d room_size_m{8.0, 5.0, 3.0};            // length x, width y, height z
  std::vector<RoomBox> boxes{{{5.5, 1.0, 0.0}, {6.5, 2.0, 1.0}}, {{1.0, 3.5, 0.0}, {2.0, 4.5, 0.6}}};
  std::vector<RoomPillar> pillars{{{4.5, 3.8}, 0.25}, {{2.0, 1.2}, 0.2}};
  Eigen::Vector3d sensor_start_m{3.0, 2.5, 0.8};         // sensor origin at t = 0, world frame
  double sensor_start_yaw_deg = 0.0;
  Eigen::Vector3d sensor_velocity_m_s = Eigen::Vector3d::Zero();  // constant, keep it inside the room
  double sensor_yaw_rate_deg_s = 0.0;
  double start_azimuth_deg = 0.0;                        // azimuth of the first firing
  Time start_time = Time::from_ns(1'704'067'200'000'000'000LL);  // first firing (2024-01-01T00:00Z)
  double max_range_m = 100.0;
  std::uint16_t data_port = 2368;
  std::uint16_t position_port = 8308;
  bool position_packets = true;
};

class Vlp16RoomGenerator {
 public:
  using EmitFn = std::function<void(Time receive_time, std::uint16_t udp_port, std::span<const std::byte> payload)>;

  // Emits every packet in receive-time order. receive_time = time the packet's last firing ends.
  static void generate(const Vlp16RoomGeneratorOptions& options, const EmitFn& emit);

  // Distance along the unit direction `direction_world` from `origin_world` to the first surface,
  // or nullopt beyond max_range_m. Exposed for tests and for scene queries.
  static std::optional<double> cast_ray(const Vlp16RoomGeneratorOptions& options, const Eigen::Vector3d& origin_world,
                                        const Eigen::Vector3d& direction_world, std::uint8_t* intensity = nullptr);

  // Sensor pose at time `t` after the start.
  static Eigen::Vector3d sensor_position(const Vlp16RoomGeneratorOptions& options, double t_s);
  static double sensor_yaw_deg(const Vlp16RoomGeneratorOptions& options, double t_s);

  static constexpr std::int64_t kPacketPeriodNs = 24 * 55296;  // 1327.104 µs → 753.5 packets/s
};

}  // namespace cairn::drivers
