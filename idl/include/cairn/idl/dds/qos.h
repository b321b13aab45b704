#pragma once
// QoS for cairn's DDS endpoints. Every endpoint states its QoS explicitly (the two stacks' defaults
// differ: dds.md §2), always with data representation XCDR1 only, which is what ROS 2 uses.
// The named profiles are the ones the ROS 2 tools expect (ros2/rmw qos_profiles.h, tf2_ros qos.hpp).

#include <cstdint>
#include <memory>

#include <dds/dds.h>

#include "cairn/core/time.h"

namespace cairn::idl::dds {

enum class Reliability { kBestEffort, kReliable };
enum class Durability { kVolatile, kTransientLocal };
enum class History { kKeepLast, kKeepAll };

struct QosSettings {
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  History history = History::kKeepLast;
  std::int32_t depth = 10;  // KEEP_LAST depth (ignored for KEEP_ALL)
  // A reliable writer whose history is full waits at most this long in write() (then write() fails).
  Duration max_blocking = Duration::milliseconds(10);
};

// rmw default: RELIABLE, VOLATILE, KEEP_LAST 10.
QosSettings default_profile();
// rmw sensor_data: BEST_EFFORT, VOLATILE, KEEP_LAST 5.
QosSettings sensor_data_profile();
// Latched topics (rt/tf_static, rt/map, rt/map/points): RELIABLE, TRANSIENT_LOCAL, KEEP_LAST `depth`.
QosSettings latched_profile(std::int32_t depth = 1);

// Owns a dds_qos_t built from QosSettings (plus optional participant USER_DATA). Start-up code only.
class Qos {
 public:
  explicit Qos(const QosSettings& settings);
  Qos();  // empty QoS (participant level)
  void set_user_data(const void* bytes, std::size_t size);
  const dds_qos_t* get() const { return qos_.get(); }

 private:
  struct Deleter {
    void operator()(dds_qos_t* q) const;
  };
  std::unique_ptr<dds_qos_t, Deleter> qos_;
};

}  // namespace cairn::idl::dds
