#include "cairn/daemon/occupancy_image.h"

#include <fstream>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "cairn/daemon/png_encoder.h"

namespace cairn::daemon {

void write_occupancy_image(const mapping::OccupancySlice& grid, const std::filesystem::path& directory,
                           const std::string& stem) {
  if (grid.width == 0 || grid.height == 0) throw std::runtime_error("occupancy image: the grid is empty");
  std::vector<std::uint8_t> gray(grid.cells.size());
  for (std::uint32_t row = 0; row < grid.height; ++row) {
    const std::size_t image_row = grid.height - 1 - row;  // images start at the top, grids at y = origin
    for (std::uint32_t column = 0; column < grid.width; ++column) {
      const std::int8_t c = grid.at(column, row);
      std::uint8_t shade = 254;  // free
      if (c == mapping::OccupancySlice::kUnknown) shade = 205;
      if (c >= mapping::OccupancySlice::kOccupiedThreshold) shade = 0;
      gray[image_row * grid.width + column] = shade;
    }
  }
  std::vector<std::uint8_t> scratch, png;
  if (Result<void> r = encode_png({grid.width, grid.height, PngColor::kGray8, gray}, 6, scratch, png); !r.ok()) {
    throw std::runtime_error("occupancy image: " + r.error().message);
  }
  std::filesystem::create_directories(directory);
  const std::filesystem::path image = directory / (stem + ".png");
  std::ofstream out(image, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!out) throw std::runtime_error("cannot write " + image.string());
  // The resolution as float32, as OccupancyGrid carries it: printed in its shortest form (0.05).
  std::ofstream yaml(directory / (stem + ".yaml"), std::ios::trunc);
  yaml << fmt::format("image: {}.png\nresolution: {}\norigin: [{}, {}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
                      "free_thresh: 0.196\n",
                      stem, static_cast<float>(grid.resolution_m), grid.origin_m.x(), grid.origin_m.y());
  if (!yaml) throw std::runtime_error("cannot write " + (directory / (stem + ".yaml")).string());
}

}  // namespace cairn::daemon
