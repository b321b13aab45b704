#include "cairn/drivers/ouster/ouster_lidar_scan.h"

#include <algorithm>

namespace cairn::drivers {

OusterLidarScan::OusterLidarScan(int w, int h, std::span<const OusterField> names)
    : width(w),
      height(h),
      timestamp_ns(static_cast<std::size_t>(w), 0),
      measurement_id(static_cast<std::size_t>(w), 0),
      status(static_cast<std::size_t>(w), 0),
      encoder_count(static_cast<std::size_t>(w), 0),
      field_names(names.begin(), names.end()),
      fields(names.size(), std::vector<std::uint32_t>(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0)) {}

void OusterLidarScan::clear() {
  frame_id = 0;
  init_id = 0;
  thermal_shutdown = 0;
  shot_limiting = 0;
  std::fill(timestamp_ns.begin(), timestamp_ns.end(), 0);
  std::fill(measurement_id.begin(), measurement_id.end(), 0);
  std::fill(status.begin(), status.end(), 0);
  std::fill(encoder_count.begin(), encoder_count.end(), 0);
  for (auto& f : fields) std::fill(f.begin(), f.end(), 0);
  packets = 0;
  valid_columns = 0;
}

const std::vector<std::uint32_t>* OusterLidarScan::field(OusterField name) const {
  for (std::size_t i = 0; i < field_names.size(); ++i) {
    if (field_names[i] == name) return &fields[i];
  }
  return nullptr;
}

std::vector<std::uint32_t>* OusterLidarScan::mutable_field(OusterField name) {
  for (std::size_t i = 0; i < field_names.size(); ++i) {
    if (field_names[i] == name) return &fields[i];
  }
  return nullptr;
}

bool OusterLidarScan::complete(int window_first, int window_last) const {
  const auto in_window = [&](int m) {
    return window_first <= window_last ? (m >= window_first && m <= window_last) : (m >= window_first || m <= window_last);
  };
  for (int m = 0; m < width; ++m) {
    if (in_window(m) && (status[static_cast<std::size_t>(m)] & 1U) == 0) return false;
  }
  return true;
}

template <typename T>
std::vector<T> destagger(std::span<const T> image, int height, int width, std::span<const int> pixel_shift_by_row) {
  std::vector<T> out(image.size(), T{});
  if (height <= 0 || width <= 0 || image.size() != static_cast<std::size_t>(height) * static_cast<std::size_t>(width) ||
      pixel_shift_by_row.size() != static_cast<std::size_t>(height)) {
    return out;
  }
  for (int u = 0; u < height; ++u) {
    const int shift = ((pixel_shift_by_row[static_cast<std::size_t>(u)] % width) + width) % width;
    const std::size_t row = static_cast<std::size_t>(u) * static_cast<std::size_t>(width);
    for (int c = 0; c < width; ++c) {
      const int src = (c - shift + width) % width;
      out[row + static_cast<std::size_t>(c)] = image[row + static_cast<std::size_t>(src)];
    }
  }
  return out;
}

template std::vector<std::uint8_t> destagger(std::span<const std::uint8_t>, int, int, std::span<const int>);
template std::vector<std::uint16_t> destagger(std::span<const std::uint16_t>, int, int, std::span<const int>);
template std::vector<std::uint32_t> destagger(std::span<const std::uint32_t>, int, int, std::span<const int>);
template std::vector<float> destagger(std::span<const float>, int, int, std::span<const int>);

}  // namespace cairn::drivers
