#include "cairn/mapping/slam2d/map_image_2d.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

namespace cairn::mapping {

MapImage2d render_map_image(std::span<const SubmapView2d> submaps, double occupied_band_m) {
  MapImage2d image;
  if (submaps.empty()) return image;
  const double r = submaps.front().submap->fine().resolution_m();
  image.resolution_m = r;
  const double band = occupied_band_m > 0.0 ? occupied_band_m : r;
  Eigen::AlignedBox2d extent;
  for (const SubmapView2d& v : submaps) {
    const Eigen::AlignedBox2i& cells = v.submap->fine_cell_bounds();
    if (cells.isEmpty()) continue;
    for (const Eigen::Vector2i& corner : {cells.min(), cells.max(), Eigen::Vector2i(cells.min().x(), cells.max().y()),
                                          Eigen::Vector2i(cells.max().x(), cells.min().y())}) {
      extent.extend(v.T_global_submap * v.submap->fine().cell_center(corner));
    }
  }
  if (extent.isEmpty()) return image;
  image.origin_x_m = std::floor(extent.min().x() / r) * r;
  image.origin_y_m = std::floor(extent.min().y() / r) * r;
  image.width = static_cast<int>(std::ceil((extent.max().x() - image.origin_x_m) / r)) + 1;
  image.height = static_cast<int>(std::ceil((extent.max().y() - image.origin_y_m) / r)) + 1;
  const std::size_t n = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  std::vector<float> sum(n, 0.0F);
  std::vector<float> weight(n, 0.0F);
  for (const SubmapView2d& v : submaps) {
    const Eigen::AlignedBox2i& cells = v.submap->fine_cell_bounds();
    if (cells.isEmpty()) continue;
    for (int y = cells.min().y(); y <= cells.max().y(); ++y) {
      for (int x = cells.min().x(); x <= cells.max().x(); ++x) {
        const Eigen::Vector2i index(x, y);
        const TsdfCell2d* c = v.submap->fine().find(index);
        if (c == nullptr || c->weight <= 0.0F) continue;
        const Eigen::Vector2d p = v.T_global_submap * v.submap->fine().cell_center(index);
        const int px = static_cast<int>(std::floor((p.x() - image.origin_x_m) / r));
        const int py = static_cast<int>(std::floor((p.y() - image.origin_y_m) / r));
        if (px < 0 || py < 0 || px >= image.width || py >= image.height) continue;
        const std::size_t k = static_cast<std::size_t>(image.height - 1 - py) * static_cast<std::size_t>(image.width) +
                              static_cast<std::size_t>(px);
        sum[k] += c->weight * c->sdf_m;
        weight[k] += c->weight;
      }
    }
  }
  image.pixels.assign(n, 205);
  for (std::size_t k = 0; k < n; ++k) {
    if (weight[k] <= 0.0F) continue;
    const double sdf = sum[k] / weight[k];
    if (std::fabs(sdf) < band) {
      image.pixels[k] = 0;
      ++image.occupied;
    } else if (sdf > 0.0) {
      image.pixels[k] = 254;
      ++image.free;
    }
  }
  return image;
}

Result<void> write_map_image(const MapImage2d& image, const std::string& dir, const std::string& stem) {
  const std::string pgm_path = dir + "/" + stem + ".pgm";
  std::ofstream pgm(pgm_path, std::ios::binary | std::ios::trunc);
  if (!pgm) return Error{"cannot write '" + pgm_path + "'"};
  pgm << "P5\n" << image.width << " " << image.height << "\n255\n";
  pgm.write(reinterpret_cast<const char*>(image.pixels.data()), static_cast<std::streamsize>(image.pixels.size()));
  pgm.close();
  if (!pgm) return Error{"write to '" + pgm_path + "' failed"};
  const std::string yaml_path = dir + "/" + stem + ".yaml";
  std::ofstream yaml(yaml_path, std::ios::trunc);
  if (!yaml) return Error{"cannot write '" + yaml_path + "'"};
  char origin[128];
  std::snprintf(origin, sizeof(origin), "[%.6f, %.6f, 0.0]", image.origin_x_m, image.origin_y_m);
  yaml << "image: " << stem << ".pgm\nresolution: " << image.resolution_m << "\norigin: " << origin
       << "\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  yaml.close();
  if (!yaml) return Error{"write to '" + yaml_path + "' failed"};
  return {};
}

}  // namespace cairn::mapping
