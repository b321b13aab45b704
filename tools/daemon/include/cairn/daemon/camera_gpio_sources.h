#pragma once
// Live device sources for V4L2 cameras and GPIO edge inputs (issue 3 items 6 and 7). Like the UDP and
// serial sources of device_source.h they open their transport in the constructor and run one thread
// that writes raw records into packet slots and delivers them:
//  * camera (TransportKind::kV4l2): one slot per frame holding a camera frame record
//    (cairn/drivers/camera/camera_frame_record.h: 48-byte header + the frame bytes as captured, MJPEG
//    passed through). Frames larger than a slot are dropped and counted as truncated; when no slot is
//    free the frame is requeued to the driver and counted as pool_exhausted (cameras are drop_oldest).
//  * GPIO (TransportKind::kGpio): one slot per edge holding a 32-byte GPIO edge record
//    (cairn/drivers/gpio/gpio_edge_record.h). Edges are never dropped: with no free slot the thread
//    waits for one (index pulses are never_drop sources).
// Both factories throw std::runtime_error "source '<name>': <transport error>" when the device is
// missing, e.g. "source 'camera': V4L2 camera /dev/video0: cannot open: No such file or directory" or
// "source 'actuator_index': GPIO gpiochip0 line 17: cannot open chip: No such file or directory".

#include <cstdint>
#include <memory>
#include <vector>

#include "cairn/daemon/device_source.h"

namespace cairn::daemon {

std::unique_ptr<DeviceSource> make_v4l2_device_source(const SourceOptions& options,
                                                      std::vector<std::uint16_t> stream_ids,
                                                      RawPacketFanout& fanout, SourceCounters& counters,
                                                      int realtime_priority);

std::unique_ptr<DeviceSource> make_gpio_device_source(const SourceOptions& options,
                                                      std::vector<std::uint16_t> stream_ids,
                                                      RawPacketFanout& fanout, SourceCounters& counters,
                                                      int realtime_priority);

}  // namespace cairn::daemon
