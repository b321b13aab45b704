#include "cairn/drivers/radar/radar_point_cloud.h"

#include <cmath>

namespace cairn::drivers {

void radar_detections_to_point_cloud(const RadarDetections& detections, const std::string& frame_id, PointCloud& cloud,
                                     std::vector<float>* dopplers_m_s) {
  cloud.clear();
  cloud.reserve(detections.detections.size());
  cloud.frame_time = detections.receive_time;
  cloud.frame_id = frame_id;
  if (dopplers_m_s != nullptr) dopplers_m_s->clear();
  for (const RadarDetection& d : detections.detections) {
    if (!d.position_m.allFinite()) continue;
    cloud.push_back(d.position_m, 0, std::isfinite(d.snr_db) ? d.snr_db : 0.0F, 0);
    if (dopplers_m_s != nullptr) dopplers_m_s->push_back(d.doppler_m_s);
  }
}

}  // namespace cairn::drivers
