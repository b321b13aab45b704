#include "known_message_types.h"

#include <array>

#include "builtin_interfaces/msg/Duration.h"
#include "builtin_interfaces/msg/Time.h"
#include "cairn_msgs/msg/Command.h"
#include "cairn_msgs/msg/CommandAck.h"
#include "cairn_msgs/msg/Status.h"
#include "geometry_msgs/msg/Point.h"
#include "geometry_msgs/msg/Pose.h"
#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/PoseWithCovariance.h"
#include "geometry_msgs/msg/Quaternion.h"
#include "geometry_msgs/msg/Transform.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "geometry_msgs/msg/Twist.h"
#include "geometry_msgs/msg/TwistWithCovariance.h"
#include "geometry_msgs/msg/Vector3.h"
#include "nav_msgs/msg/MapMetaData.h"
#include "nav_msgs/msg/OccupancyGrid.h"
#include "nav_msgs/msg/Odometry.h"
#include "nav_msgs/msg/Path.h"
#include "sensor_msgs/msg/CompressedImage.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "sensor_msgs/msg/PointField.h"
#include "std_msgs/msg/ColorRGBA.h"
#include "std_msgs/msg/Header.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "visualization_msgs/msg/Marker.h"
#include "visualization_msgs/msg/MarkerArray.h"
#include "visualization_msgs/msg/MeshFile.h"
#include "visualization_msgs/msg/UVCoordinate.h"

namespace cairn::station {
namespace {

// Every message of idl/msg (nested ones too: any ROS message may be published on its own).
const std::array<const dds_topic_descriptor_t*, 33> kDescriptors = {
    &builtin_interfaces_msg_dds__Duration__desc,      &builtin_interfaces_msg_dds__Time__desc,
    &cairn_msgs_msg_dds__Command__desc,               &cairn_msgs_msg_dds__CommandAck__desc,
    &cairn_msgs_msg_dds__SourceStatus__desc,          &cairn_msgs_msg_dds__QueueStatus__desc,
    &cairn_msgs_msg_dds__StageStatus__desc,           &cairn_msgs_msg_dds__Status__desc,
    &geometry_msgs_msg_dds__Point__desc,              &geometry_msgs_msg_dds__Pose__desc,
    &geometry_msgs_msg_dds__PoseStamped__desc,        &geometry_msgs_msg_dds__PoseWithCovariance__desc,
    &geometry_msgs_msg_dds__Quaternion__desc,         &geometry_msgs_msg_dds__Transform__desc,
    &geometry_msgs_msg_dds__TransformStamped__desc,   &geometry_msgs_msg_dds__Twist__desc,
    &geometry_msgs_msg_dds__TwistWithCovariance__desc, &geometry_msgs_msg_dds__Vector3__desc,
    &nav_msgs_msg_dds__MapMetaData__desc,             &nav_msgs_msg_dds__OccupancyGrid__desc,
    &nav_msgs_msg_dds__Odometry__desc,                &nav_msgs_msg_dds__Path__desc,
    &sensor_msgs_msg_dds__CompressedImage__desc,      &sensor_msgs_msg_dds__Imu__desc,
    &sensor_msgs_msg_dds__PointCloud2__desc,          &sensor_msgs_msg_dds__PointField__desc,
    &std_msgs_msg_dds__ColorRGBA__desc,               &std_msgs_msg_dds__Header__desc,
    &tf2_msgs_msg_dds__TFMessage__desc,               &visualization_msgs_msg_dds__Marker__desc,
    &visualization_msgs_msg_dds__MarkerArray__desc,   &visualization_msgs_msg_dds__MeshFile__desc,
    &visualization_msgs_msg_dds__UVCoordinate__desc};

}  // namespace

const dds_topic_descriptor_t* known_message_type(std::string_view dds_type_name) {
  for (const dds_topic_descriptor_t* d : kDescriptors) {
    if (dds_type_name == d->m_typename) return d;
  }
  return nullptr;
}

}  // namespace cairn::station
