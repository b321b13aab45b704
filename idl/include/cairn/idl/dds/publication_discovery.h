#pragma once
// What the other participants on the domain publish (DDS built-in DCPSPublication topic): topic and
// type names and the offered reliability/durability. For ground-station tools (`cairn-station topics`).

#include <string>
#include <vector>

#include "cairn/core/time.h"
#include "cairn/idl/dds/participant.h"
#include "cairn/idl/dds/qos.h"

namespace cairn::idl::dds {

struct DiscoveredPublication {
  std::string topic_name;  // DDS name, e.g. "rt/points"
  std::string type_name;   // e.g. "sensor_msgs::msg::dds_::PointCloud2_"
  Reliability reliability = Reliability::kBestEffort;
  Durability durability = Durability::kVolatile;
  bool local = false;      // published by this participant
};

// Collects publications for `wait` (discovery takes tens of ms to ~1 s), one entry per writer.
// Throws std::runtime_error if the built-in reader cannot be created.
std::vector<DiscoveredPublication> discover_publications(const Participant& participant, Duration wait);

}  // namespace cairn::idl::dds
