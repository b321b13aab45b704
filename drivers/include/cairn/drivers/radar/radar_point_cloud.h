#pragma once
// Radar detections → cairn::PointCloud for the mapping and recording paths. One point per
// detection in the sensor frame, intensity = SNR in dB (0 when the SNR is unknown/NaN), ring 0,
// time offset 0 (a radar frame is one instant), frame_time = the detections' receive time.
// Doppler does not fit PointCloud: `dopplers_m_s`, when given, receives it in the same order.

#include <string>
#include <vector>

#include "cairn/core/measurements.h"
#include "cairn/core/point_cloud.h"

namespace cairn::drivers {

// Replaces the contents of `cloud` (capacity kept). Detections with a non-finite position are
// skipped (and their doppler too).
void radar_detections_to_point_cloud(const RadarDetections& detections, const std::string& frame_id, PointCloud& cloud,
                                     std::vector<float>* dopplers_m_s = nullptr);

}  // namespace cairn::drivers
