#pragma once
// Rasterises the submaps of a 2D SLAM run into one occupancy-style image in the global frame, and
// writes it in the ROS map_server form (8-bit binary PGM + YAML; no image library needed).
// Every known fine-grid cell of every submap is placed at its submap's global pose; per pixel the
// weighted mean signed distance of the cells landing there decides: |sdf| below occupied_band_m is
// occupied (0, black), larger positive is free (254, white), no observation is unknown (205).
// Row 0 of `pixels` is the top of the image (largest y).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/mapping/slam2d/slam_2d.h"

namespace cairn::mapping {

struct MapImage2d {
  int width = 0;
  int height = 0;
  double resolution_m = 0.05;
  double origin_x_m = 0.0;  // global position of the lower-left corner of pixel (0, height - 1)
  double origin_y_m = 0.0;
  std::vector<std::uint8_t> pixels;  // width * height, row-major, top row first
  std::size_t occupied = 0;
  std::size_t free = 0;
};

// occupied_band_m <= 0 uses the resolution. Empty input gives a 0 x 0 image.
MapImage2d render_map_image(std::span<const SubmapView2d> submaps, double occupied_band_m = 0.0);

// Writes <dir>/<stem>.pgm and <dir>/<stem>.yaml (map_server keys: image, resolution, origin,
// negate, occupied_thresh, free_thresh).
Result<void> write_map_image(const MapImage2d& image, const std::string& dir, const std::string& stem);

}  // namespace cairn::mapping
