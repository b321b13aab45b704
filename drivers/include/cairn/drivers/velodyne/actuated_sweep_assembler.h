#pragma once
// Assembles the points of a lidar on a spinning actuator (tilted VLP-16 of the Asterix/Telemax robots)
// into sweeps in the robot base frame: every point is moved by the mount transform at its own time,
//   T_base_sensor(t) = T_base_actuator · Rz(θ(t)) · T_base_actuator⁻¹ · T_base_sensor(θ=0)
// (config/README.md, `mount` / `actuated_mount`), with θ(t) from an ActuatorAngleModel. A sweep is
// the points of one `sweep_turns` actuator turn (0.5: a tilted 360° lidar already covers the sphere
// every half turn; 1: full turn, each direction seen twice): it ends when ⌊θ / (2π·sweep_turns)⌋
// changes, so sweeps start at θ = 0 and θ = π (or at θ = 0 only). A sweep is handed over as soon as
// the angle model and the newest point are both past its end (not only when a point of the next sweep
// is placed, which would hold every sweep back until the following index pulse).
//
// Latency: a point is placed once the angle model covers its time (a later index pulse or encoder
// sample arrived), so θ is interpolated, not extrapolated. Points wait at most `max_latency` behind
// the newest point; then θ is extrapolated (counted). Points for which the model has no angle at all
// (before the first pulse, or after a long pulse outage) are dropped and counted.
// Allocation: the sweep clouds and the pending buffer are reserved up front. Not thread-safe.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/point_cloud.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/drivers/velodyne/actuator_angle_model.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"

namespace cairn::drivers {

struct ActuatedSweepAssemblerOptions {
  Rigid3d base_from_actuator;                    // T_base_actuator: spin-axis frame, z = spin axis
  Rigid3d base_from_sensor_at_zero;              // T_base_sensor at θ = 0 (the profile's `mount`)
  double sweep_turns = 0.5;                      // 0.5 or 1
  Duration max_latency = Duration::seconds(3.0); // longest wait for the angle model before extrapolating
  std::size_t capacity_points = 1 << 19;         // per sweep cloud (a VLP-16 gives ~300k points/s)
  std::string frame_id = "base_link";
};

struct ActuatedSweepStats {
  std::int64_t sweep_index = 0;        // ⌊θ / (2π·sweep_turns)⌋ of the sweep's points
  std::size_t points = 0;
  std::size_t extrapolated_points = 0; // placed with an extrapolated angle
  double first_angle_rad = 0.0;        // θ of the first and last point (unwrapped)
  double last_angle_rad = 0.0;
  bool partial = false;                // emitted by flush()
};

class ActuatedSweepAssembler {
 public:
  using SweepCallback = std::function<void(const PointCloud& cloud, const ActuatedSweepStats& stats)>;

  // Throws std::invalid_argument unless sweep_turns is 0.5 or 1 (start-up path).
  explicit ActuatedSweepAssembler(ActuatedSweepAssemblerOptions options);

  // Queues the points of one packet (sensor frame, point time = packet_time + time_offset_ns) and
  // places every queued point that `angles` now covers, calling `on_sweep` for each completed sweep
  // (the cloud is valid only during the call).
  void add_packet(Time packet_time, std::span<const VelodynePoint> points, const ActuatorAngleModel& angles,
                  const SweepCallback& on_sweep);
  // Places the points `angles` covers without adding new ones (after an index pulse arrived).
  void update(const ActuatorAngleModel& angles, const SweepCallback& on_sweep);
  // Places every queued point (extrapolating where needed) and emits the partial sweep, if any.
  void flush(const ActuatorAngleModel& angles, const SweepCallback& on_sweep);

  // The time-varying mount transform at actuator angle θ.
  static Rigid3d base_from_sensor(const Rigid3d& base_from_actuator, const Rigid3d& base_from_sensor_at_zero,
                                  double angle_rad);

  std::size_t pending_points() const { return pending_.size() - head_; }
  std::uint64_t dropped_without_angle() const { return dropped_without_angle_; }
  std::size_t sweeps_emitted() const { return sweeps_emitted_; }

 private:
  struct Pending {
    Time t;
    Eigen::Vector3f p;
    float intensity;
    std::uint16_t ring;
  };
  void drain(const ActuatorAngleModel& angles, bool force, const SweepCallback& on_sweep);
  void place(const Pending& q, const ActuatorAngle& angle, const SweepCallback& on_sweep);
  void emit_if_complete(const ActuatorAngleModel& angles, Time covered, const SweepCallback& on_sweep);
  void emit(const SweepCallback& on_sweep, bool partial);

  ActuatedSweepAssemblerOptions options_;
  Rigid3d actuator_from_base_;
  Rigid3d actuator_from_sensor_at_zero_;  // T_base_actuator⁻¹ · T_base_sensor(0)
  Eigen::Matrix3d actuator_rotation_;     // its rotation and translation
  Eigen::Vector3d actuator_translation_;
  Eigen::Matrix3d base_rotation_;         // T_base_actuator's
  Eigen::Vector3d base_translation_;
  std::vector<Pending> pending_;
  std::size_t head_ = 0;
  Time newest_ = Time::min();
  Time last_placed_ = Time::min();  // time of the newest point placed in a sweep
  PointCloud current_;
  PointCloud emitting_;
  ActuatedSweepStats stats_;
  std::uint64_t dropped_without_angle_ = 0;
  std::size_t sweeps_emitted_ = 0;
};

}  // namespace cairn::drivers
