#pragma once
// A topic of one generated type. `name` is the DDS name: ROS topic /a/b is "rt/a/b" (dds.md §3); the
// type name comes from the idlc descriptor (e.g. "sensor_msgs::msg::dds_::PointCloud2_").

#include <string>

#include <dds/dds.h>

#include "cairn/idl/dds/participant.h"

namespace cairn::idl::dds {

class Topic {
 public:
  // Throws std::runtime_error on failure.
  Topic(const Participant& participant, const std::string& name, const dds_topic_descriptor_t& descriptor);
  ~Topic();
  Topic(const Topic&) = delete;
  Topic& operator=(const Topic&) = delete;

  dds_entity_t handle() const { return topic_; }
  dds_entity_t participant() const { return participant_; }
  const std::string& name() const { return name_; }

 private:
  dds_entity_t participant_;
  dds_entity_t topic_ = 0;
  std::string name_;
};

}  // namespace cairn::idl::dds
