#pragma once
// One Ouster frame as decoded fields, like ouster-sdk's LidarScan: per-column headers (W entries) and
// per-pixel fields as H×W row-major arrays in the **staggered** (as-measured) layout: element
// [row * W + measurement_id]. Columns never received (lost packets, outside the column window,
// status invalid) have timestamp, measurement id, status and every pixel 0.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "cairn/drivers/ouster/ouster_packet_format.h"

namespace cairn::drivers {

struct OusterLidarScan {
  int width = 0;   // W, columns_per_frame
  int height = 0;  // H, pixels_per_column
  std::uint32_t frame_id = 0;
  std::uint32_t init_id = 0;  // from the packet header (0 for LEGACY)
  std::uint8_t thermal_shutdown = 0;   // last packet's status nibble
  std::uint8_t shot_limiting = 0;

  std::vector<std::uint64_t> timestamp_ns;     // W
  std::vector<std::uint16_t> measurement_id;   // W
  std::vector<std::uint32_t> status;           // W
  std::vector<std::uint32_t> encoder_count;    // W, LEGACY only
  std::vector<OusterField> field_names;        // parallel to `fields`
  std::vector<std::vector<std::uint32_t>> fields;  // H×W each, values in the field's unit (range mm)

  std::uint32_t packets = 0;         // packets that contributed
  std::uint32_t valid_columns = 0;   // columns with data

  OusterLidarScan() = default;
  OusterLidarScan(int w, int h, std::span<const OusterField> names);
  // Zeroes every array (keeps the shape and the allocation).
  void clear();

  // nullptr when the scan does not hold the field.
  const std::vector<std::uint32_t>* field(OusterField name) const;
  std::vector<std::uint32_t>* mutable_field(OusterField name);
  // Every column in [first, last] of the column window received and valid.
  bool complete(int window_first, int window_last) const;
};

// destaggered[u][c] = staggered[u][(c − shift[u]) mod W] (protocols.md §2.6). `image` is H×W
// row-major; `pixel_shift_by_row` has H entries (otherwise, or when the image is not H×W, the result
// is all zeros). Instantiated for uint8_t, uint16_t, uint32_t and float.
template <typename T>
std::vector<T> destagger(std::span<const T> image, int height, int width, std::span<const int> pixel_shift_by_row);

}  // namespace cairn::drivers
