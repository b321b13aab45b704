#pragma once
// cairn-station's views of the samples it receives: JSON with the same keys the daemon's --dds-log uses
// (so tests can compare both), and the PLY export of a received map cloud.

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "cairn/mapping/occupancy_slice.h"
#include "cairn/mapping/voxel_point.h"
#include "cairn_msgs/msg/CommandAck.h"
#include "cairn_msgs/msg/Status.h"
#include "nav_msgs/msg/OccupancyGrid.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/CompressedImage.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace cairn::station {

nlohmann::json to_json(const sensor_msgs_msg_dds__PointCloud2_& m);
nlohmann::json to_json(const tf2_msgs_msg_dds__TFMessage_& m);
nlohmann::json to_json(const cairn_msgs_msg_dds__Status_& m);
nlohmann::json to_json(const cairn_msgs_msg_dds__CommandAck_& m);
nlohmann::json to_json(const nav_msgs_msg_dds__Odometry_& m);
nlohmann::json to_json(const sensor_msgs_msg_dds__Imu_& m);
nlohmann::json to_json(const sensor_msgs_msg_dds__CompressedImage_& m);  // data as size + CRC-32

// One screen of a Status sample for `cairn-station status`.
std::string status_screen(const cairn_msgs_msg_dds__Status_& m);

// Writes the x, y, z (and intensity, when present) float32 fields of a little-endian PointCloud2 as a
// binary PLY (cairn's map layout). Returns the number of points written; throws on a cloud without
// float32 x/y/z or on an I/O error.
// The cloud's points as map points (count 1 each); throws on a layout without little-endian float32
// x, y, z, with a field beyond point_step, or with less data than width · height · point_step.
std::vector<mapping::VoxelPoint> cloud_points(const sensor_msgs_msg_dds__PointCloud2_& m);

// A top view of map points as an 8-bit grey PNG: one pixel per `resolution_m` cell (coarser if the map
// would exceed `max_side_px`), white where no point fell, otherwise the cell's highest point from dark
// (lowest z of the cloud) to light grey (highest). Image row 0 is the largest y. Throws when there is no
// finite point or the file cannot be written.
struct TopViewImage {
  std::uint32_t width = 0, height = 0;
  double resolution_m = 0.0;
  Eigen::Vector2d origin_xy = Eigen::Vector2d::Zero();  // map x, y of the lower-left pixel's corner
  std::size_t occupied_cells = 0;
};
TopViewImage write_top_view_png(const std::vector<mapping::VoxelPoint>& points, const std::filesystem::path& path,
                                double resolution_m = 0.05, std::uint32_t max_side_px = 4096);

// The grid of an OccupancyGrid sample (origin orientation ignored: cairnd's grids are axis-aligned);
// empty when the data length does not match width x height.
mapping::OccupancySlice occupancy_slice(const nav_msgs_msg_dds__OccupancyGrid_& grid);

}  // namespace cairn::station
