#pragma once
// Writes an occupancy grid as the image + YAML pair ROS's map_server reads: STEM.png (8-bit grey,
// free 254, occupied 0, unknown 205, top row = highest y) and STEM.yaml (image, resolution, origin,
// negate 0, occupied_thresh 0.65, free_thresh 0.196). Used by `cairn-station save-map` for rt/map and by
// `cairn map --map-dir` for the slice of its map.

#include <filesystem>

#include "cairn/mapping/occupancy_slice.h"

namespace cairn::daemon {

// Throws std::runtime_error when the grid is empty or a file cannot be written.
void write_occupancy_image(const mapping::OccupancySlice& grid, const std::filesystem::path& directory,
                           const std::string& stem = "occupancy");

}  // namespace cairn::daemon
