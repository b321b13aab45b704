#pragma once
// Decoder and sweep-assembly options of a Velodyne source, derived from its profile entry; shared by
// the daemon's Velodyne stage and the offline 3D mapper so both decode a recording the same way.

#include "cairn/daemon/profile.h"
#include "cairn/drivers/velodyne/actuated_sweep_assembler.h"
#include "cairn/drivers/velodyne/velodyne_calibration.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"

namespace cairn::daemon {

// The calibration model of the profile's device (never the packet's product byte, which old firmware
// misreports).
drivers::VelodyneModel velodyne_model(DeviceKind device);

// Range gate from the source's `lidar` section.
drivers::VelodyneDecoderOptions velodyne_decoder_options(const SourceOptions& source);

// The actuated mount's sweep assembly; requires source.actuated_mount.
drivers::ActuatedSweepAssemblerOptions actuated_sweep_options(const SourceOptions& source);

}  // namespace cairn::daemon
