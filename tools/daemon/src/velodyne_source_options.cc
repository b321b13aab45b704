#include "cairn/daemon/velodyne_source_options.h"

#include <algorithm>

namespace cairn::daemon {

drivers::VelodyneModel velodyne_model(DeviceKind device) {
  switch (device) {
    case DeviceKind::kVelodyneVlp32c: return drivers::VelodyneModel::kVlp32c;
    case DeviceKind::kVelodyneHdl32e: return drivers::VelodyneModel::kHdl32e;
    default: return drivers::VelodyneModel::kVlp16;
  }
}

drivers::VelodyneDecoderOptions velodyne_decoder_options(const SourceOptions& source) {
  drivers::VelodyneDecoderOptions o;
  if (source.lidar) {
    o.min_range_m = source.lidar->min_range_m;
    o.max_range_m = source.lidar->max_range_m;
  }
  return o;
}

drivers::ActuatedSweepAssemblerOptions actuated_sweep_options(const SourceOptions& source) {
  const ActuatedMountOptions& mount = *source.actuated_mount;
  drivers::ActuatedSweepAssemblerOptions o;
  o.base_from_actuator = mount.T_base_actuator;
  o.base_from_sensor_at_zero = source.T_base_sensor;
  o.sweep_turns = mount.sweep_turns;
  // A VLP-32C gives ~1.2 M points/s in dual return; size the sweep for the slowest turn.
  const double seconds = mount.sweep_turns / mount.nominal_rate_hz;
  o.capacity_points = static_cast<std::size_t>(std::min(4.0e6, 320000.0 * seconds * 1.3));
  return o;
}

}  // namespace cairn::daemon
